#include "math/response.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>

#include "math/nnls.h"

namespace relight::math {

double CameraResponse::linear(double z, int c) const {
  z = std::clamp(std::isfinite(z) ? z : 0.0, 0.0, 1.0);
  switch (curve) {
    case ResponseCurve::linear:
      return z;
    case ResponseCurve::gamma:
      return std::pow(z, gamma);
    case ResponseCurve::srgb:
      return z <= 0.04045 ? z / 12.92 : std::pow((z + 0.055) / 1.055, 2.4);
    case ResponseCurve::table: {
      const auto& g = log_table[static_cast<std::size_t>(std::clamp(c, 0, 2))];
      assert(g.size() == 256);
      const double x = z * 255.0;
      const auto i0 = static_cast<std::size_t>(std::min(254.0, std::floor(x)));
      const double f = x - static_cast<double>(i0);
      return std::exp((1.0 - f) * g[i0] + f * g[i0 + 1]);
    }
  }
  return z;
}

double hat_weight(double z, double low, double high) {
  if (!(z > low) || !(z < high)) return 0.0;
  const double mid = 0.5 * (low + high), half = 0.5 * (high - low);
  return 1.0 - std::abs(z - mid) / half;
}

std::vector<double> solve_debevec_malik(std::span<const std::uint8_t> codes, int pixels,
                                        std::span<const double> log_exposures, double lambda) {
  const auto images = log_exposures.size();
  const auto p = static_cast<std::size_t>(pixels);
  assert(codes.size() == p * images);
  const std::size_t n = 256 + p;
  std::vector<double> ata(n * n, 0.0), atb(n, 0.0);
  // Adds the row sum_k coef[k] x[idx[k]] = rhs to the normal equations.
  auto add_row = [&](std::span<const std::size_t> idx, std::span<const double> coef, double rhs) {
    for (std::size_t a = 0; a < idx.size(); ++a) {
      atb[idx[a]] += coef[a] * rhs;
      for (std::size_t b = 0; b < idx.size(); ++b) ata[idx[a] * n + idx[b]] += coef[a] * coef[b];
    }
  };
  auto weight = [](int z) { return static_cast<double>(std::min(z, 255 - z)); };
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < images; ++j) {
      const int z = codes[i * images + j];
      const double w = weight(z);
      if (w <= 0.0) continue;
      const std::size_t idx[2] = {static_cast<std::size_t>(z), 256 + i};
      const double coef[2] = {w, -w};
      add_row(idx, coef, w * log_exposures[j]);
    }
  {
    const std::size_t idx[1] = {128};
    const double coef[1] = {1.0};
    add_row(idx, coef, 0.0);
  }
  for (int z = 1; z < 255; ++z) {
    const double w = lambda * weight(z);
    if (w <= 0.0) continue;
    const std::size_t idx[3] = {static_cast<std::size_t>(z - 1), static_cast<std::size_t>(z),
                                static_cast<std::size_t>(z + 1)};
    const double coef[3] = {w, -2.0 * w, w};
    add_row(idx, coef, 0.0);
  }
  double max_diag = 0.0;
  for (std::size_t i = 0; i < n; ++i) max_diag = std::max(max_diag, ata[i * n + i]);
  // The ridge pins unknowns nothing constrains (codes never seen, points always clipped).
  const double ridge = 1e-9 * std::max(max_diag, 1.0);
  for (std::size_t i = 0; i < n; ++i) ata[i * n + i] += ridge;
  std::vector<double> x;
  std::vector<double> g(256, 0.0);
  if (!cholesky_solve(ata, atb, static_cast<int>(n), x, 1e-15)) {
    for (int z = 0; z < 256; ++z) g[static_cast<std::size_t>(z)] = std::log(std::max(z, 1) / 128.0);
    return g;
  }
  for (std::size_t z = 0; z < 256; ++z) g[z] = std::isfinite(x[z]) ? x[z] : 0.0;
  for (std::size_t z = 1; z < 256; ++z) g[z] = std::max(g[z], g[z - 1]);
  return g;
}

}  // namespace relight::math
