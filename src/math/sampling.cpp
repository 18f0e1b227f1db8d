#include "math/sampling.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <random>

namespace relight::math {

namespace {

// The index k with cdf[k] <= u < cdf[k + 1], skipping zero-width intervals.
std::size_t find_interval(const double* cdf, std::size_t n, double u) {
  const double* it = std::upper_bound(cdf, cdf + n + 1, u);
  std::size_t k = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - cdf - 1, 0));
  k = std::min(k, n - 1);
  while (k + 1 < n && cdf[k + 1] <= cdf[k]) ++k;  // never land on an empty interval
  while (k > 0 && cdf[k + 1] <= cdf[k]) --k;
  return k;
}

}  // namespace

LatLongDistribution::LatLongDistribution(const Image& map)
    : width_(map.width), height_(map.height) {
  const auto w = static_cast<std::size_t>(width_), h = static_cast<std::size_t>(height_);
  row_cdf_.assign(h + 1, 0.0);
  col_cdf_.assign(h * (w + 1), 0.0);
  if (map.empty()) return;
  const int used = std::min(map.channels, 3);
  const std::vector<double> solid = latlong_row_solid_angles(width_, height_);
  for (std::size_t j = 0; j < h; ++j) {
    double* c = col_cdf_.data() + j * (w + 1);
    for (std::size_t i = 0; i < w; ++i) {
      double s = 0.0;
      const float* px = map.pixel(static_cast<int>(i), static_cast<int>(j));
      for (int k = 0; k < used; ++k)
        if (std::isfinite(px[k]) && px[k] > 0.0f) s += px[k];
      c[i + 1] = c[i] + s / used * solid[j];
    }
    row_cdf_[j + 1] = row_cdf_[j] + c[w];
    if (c[w] > 0.0)
      for (std::size_t i = 1; i <= w; ++i) c[i] /= c[w];
  }
  total_ = row_cdf_[h];
  if (total_ > 0.0)
    for (double& v : row_cdf_) v /= total_;
}

LatLongCoord LatLongDistribution::sample(double u1, double u2) const {
  assert(!empty());
  const auto w = static_cast<std::size_t>(width_), h = static_cast<std::size_t>(height_);
  const std::size_t j = find_interval(row_cdf_.data(), h, u2);
  const double fv = (u2 - row_cdf_[j]) / (row_cdf_[j + 1] - row_cdf_[j]);
  const double* c = col_cdf_.data() + j * (w + 1);
  const std::size_t i = find_interval(c, w, u1);
  const double fu = (u1 - c[i]) / (c[i + 1] - c[i]);
  return {static_cast<double>(i) + std::clamp(fu, 0.0, 1.0),
          static_cast<double>(j) + std::clamp(fv, 0.0, 1.0)};
}

double LatLongDistribution::pixel_probability(int i, int j) const {
  if (empty()) return 0.0;
  const auto w = static_cast<std::size_t>(width_);
  const auto uj = static_cast<std::size_t>(j), ui = static_cast<std::size_t>(i);
  const double* c = col_cdf_.data() + uj * (w + 1);
  return (row_cdf_[uj + 1] - row_cdf_[uj]) * (c[ui + 1] - c[ui]);
}

std::array<double, 2> LatLongDistribution::invert(LatLongCoord coord) const {
  const auto w = static_cast<std::size_t>(width_), h = static_cast<std::size_t>(height_);
  const auto j = static_cast<std::size_t>(std::clamp(std::floor(coord.v), 0.0, h - 1.0));
  const auto i = static_cast<std::size_t>(std::clamp(std::floor(coord.u), 0.0, w - 1.0));
  const double fv = coord.v - static_cast<double>(j), fu = coord.u - static_cast<double>(i);
  const double* c = col_cdf_.data() + j * (w + 1);
  return {c[i] + fu * (c[i + 1] - c[i]), row_cdf_[j] + fv * (row_cdf_[j + 1] - row_cdf_[j])};
}

std::vector<Vec3> importance_sample_directions(const Image& map, int count, std::uint64_t seed) {
  LatLongDistribution dist(map);
  std::vector<Vec3> out;
  if (dist.empty() || count <= 0) return out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  out.reserve(static_cast<std::size_t>(count));
  for (int s = 0; s < count; ++s) {
    const double u1 = uni(rng), u2 = uni(rng);
    out.push_back(direction_from_latlong_coord(dist.sample(u1, u2), map.width, map.height));
  }
  return out;
}

}  // namespace relight::math
