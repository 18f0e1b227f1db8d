#include "stages/loo_sampling.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <random>

#include "base/error.h"
#include "io/image_io.h"
#include "math/vec.h"

namespace relight::stages {

using artifacts::LightSet;
using artifacts::StackView;

std::vector<double> left_out_weights(const LightSet& lights, int k, LooInterpolation interpolation,
                                     double sigma_rad) {
  const int n = static_cast<int>(lights.directions.size());
  assert(n >= 2 && k >= 0 && k < n);
  const math::Vec3 dk = lights.directions[k];
  std::vector<double> w(n, 0.0);
  if (interpolation == LooInterpolation::nearest) {
    int best = -1;
    double best_dot = -2;
    for (int j = 0; j < n; ++j)
      if (j != k && math::dot(lights.directions[j], dk) > best_dot) {
        best_dot = math::dot(lights.directions[j], dk);
        best = j;
      }
    w[best] = 1.0;
    return w;
  }
  // Relative to the best dot product so at least one weight is 1 (no underflow to 0/0).
  double top = -2;
  for (int j = 0; j < n; ++j)
    if (j != k) top = std::max(top, math::dot(lights.directions[j], dk));
  double sum = 0;
  for (int j = 0; j < n; ++j) {
    if (j == k) continue;
    w[j] = std::exp((math::dot(lights.directions[j], dk) - top) / (sigma_rad * sigma_rad));
    sum += w[j];
  }
  for (double& v : w) v /= sum;
  return w;
}

namespace {

/// The first `m` of a seeded Fisher-Yates shuffle of 0 .. n-1, ascending (all when m is 0 or
/// >= n). Uses the raw mt19937_64 stream (specified by the standard), so the draw is the same
/// on every platform.
std::vector<std::uint32_t> draw_indices(std::size_t n, std::size_t m, std::mt19937_64& rng) {
  std::vector<std::uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  if (m == 0 || m >= n) return all;
  for (std::size_t i = 0; i < m; ++i) std::swap(all[i], all[i + rng() % (n - i)]);
  all.resize(m);
  std::sort(all.begin(), all.end());
  return all;
}

double sample_variance(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double s = 0;
  for (double v : x) s += (v - mean) * (v - mean);
  return s / static_cast<double>(x.size() - 1);
}

/// Element (image i, channel c, stored pixel j).
float element(const StackView& v, int i, int c, std::size_t j) {
  const std::size_t at = (static_cast<std::size_t>(i) * 3 + c) * v.stored + j;
  return v.value(at);
}

}  // namespace

LooDraw draw_sample(const StackView& v, const Image* mask, const LooSampling& s) {
  std::mt19937_64 rng(s.seed);
  LooDraw d;
  for (std::uint32_t k : draw_indices(static_cast<std::size_t>(v.images),
                                      static_cast<std::size_t>(s.lights), rng))
    d.lights.push_back(static_cast<int>(k));
  std::vector<std::uint32_t> inside;
  for (std::size_t j = 0; j < v.stored; ++j) {
    const std::size_t p = v.compacted() ? v.pixel_index[j] : j;
    if (mask == nullptr || mask->data[p] > 0.5f) inside.push_back(static_cast<std::uint32_t>(j));
  }
  if (inside.empty()) fail("evaluate: no object pixel to compare (the mask is empty)");
  d.candidates = inside.size();
  for (std::uint32_t i : draw_indices(inside.size(), static_cast<std::size_t>(s.pixels), rng))
    d.stored.push_back(inside[i]);
  return d;
}

LooSample::LooSample(const artifacts::Stack& stack, const LooDraw& draw) : view_(stack.view()) {
  const StackView& v = view_;
  const std::size_t n = draw.stored.size();
  const std::size_t copy_bytes = static_cast<std::size_t>(v.images) * 3 * n * sizeof(float);
  if (n == 0 || copy_bytes > v.bytes() / 4) {
    draw_ = draw;
    return;
  }
  values_.resize(static_cast<std::size_t>(v.images) * 3 * n);
  pixels_.resize(n);
  for (std::size_t q = 0; q < n; ++q)
    pixels_[q] = v.compacted() ? v.pixel_index[draw.stored[q]] : draw.stored[q];
  for (int i = 0; i < v.images; ++i) {
    for (int c = 0; c < 3; ++c) {
      float* out = values_.data() + (static_cast<std::size_t>(i) * 3 + c) * n;
      for (std::size_t q = 0; q < n; ++q) out[q] = element(v, i, c, draw.stored[q]);
    }
    stack.drop_resident(i);
  }
  view_.dtype = io::DType::f32;
  view_.f32 = values_.data();
  view_.f16 = nullptr;
  view_.u8 = nullptr;
  view_.code_values = nullptr;
  view_.pixel_index = pixels_.data();
  view_.stored = n;
  draw_.lights = draw.lights;
  draw_.candidates = draw.candidates;
  draw_.stored.resize(n);
  for (std::size_t q = 0; q < n; ++q) draw_.stored[q] = static_cast<std::uint32_t>(q);
}

LooEstimate estimate_left_out(const StackView& v, const LightSet& lights, const LooDraw& draw,
                              LooInterpolation interpolation, double sigma_rad,
                              const std::function<void(int, int)>& progress) {
  LooEstimate out;
  out.lights_total = v.images;
  out.pixels_sampled = draw.stored.size();
  out.pixels_total = draw.candidates;
  const std::size_t n = draw.stored.size();
  const double pixel_fpc = 1.0 - static_cast<double>(n) / static_cast<double>(draw.candidates);
  std::vector<double> a(n), b(n), pred(3 * n);
  for (std::size_t t = 0; t < draw.lights.size(); ++t) {
    const int k = draw.lights[t];
    const std::vector<double> w = left_out_weights(lights, k, interpolation, sigma_rad);
    std::fill(pred.begin(), pred.end(), 0.0);
    for (int j = 0; j < v.images; ++j) {
      if (w[j] < 1e-12) continue;
      for (int c = 0; c < 3; ++c) {
        const double f = w[j] * lights.intensities[k][c] / lights.intensities[j][c];
        for (std::size_t q = 0; q < n; ++q) pred[3 * q + c] += f * element(v, j, c, draw.stored[q]);
      }
    }
    double sa = 0, sb = 0, peak = 0;
    for (std::size_t q = 0; q < n; ++q) {
      a[q] = b[q] = 0;
      for (int c = 0; c < 3; ++c) {
        const double r = element(v, k, c, draw.stored[q]);
        a[q] += (pred[3 * q + c] - r) * (pred[3 * q + c] - r);
        b[q] += r * r;
        peak = std::max(peak, r);
      }
      sa += a[q];
      sb += b[q];
    }
    LooLight l;
    l.light = k;
    const double mse = sa / static_cast<double>(3 * n);
    l.rmse = std::sqrt(mse);
    const double ratio = sb > 0 ? sa / sb : 0.0;
    l.relative_rmse = sb > 0 ? std::sqrt(ratio) : l.rmse;
    l.psnr_db =
        mse > 0 && peak > 0 ? std::min(200.0, 10.0 * std::log10(peak * peak / mse)) : 200.0;
    if (pixel_fpc > 0 && n >= 2 && sb > 0 && ratio > 0) {
      std::vector<double> resid(n);
      for (std::size_t q = 0; q < n; ++q) resid[q] = a[q] - ratio * b[q];
      const double mean_b = sb / static_cast<double>(n);
      const double var_ratio =
          pixel_fpc * sample_variance(resid) / (static_cast<double>(n) * mean_b * mean_b);
      l.variance = var_ratio / (4.0 * ratio);
    }
    out.lights.push_back(l);
    if (progress) progress(static_cast<int>(t + 1), static_cast<int>(draw.lights.size()));
  }
  const double m = static_cast<double>(out.lights.size());
  std::vector<double> rel;
  double within = 0;
  for (const auto& l : out.lights) {
    rel.push_back(l.relative_rmse);
    out.mean_psnr_db += l.psnr_db / m;
    out.max_relative_rmse = std::max(out.max_relative_rmse, l.relative_rmse);
    within += l.variance;
  }
  out.mean_relative_rmse = std::accumulate(rel.begin(), rel.end(), 0.0) / m;
  const double f_lights = m / static_cast<double>(v.images);
  const double var = (1.0 - f_lights) * sample_variance(rel) / m + f_lights * within / (m * m);
  out.standard_error = std::sqrt(std::max(0.0, var));
  return out;
}

}  // namespace relight::stages
