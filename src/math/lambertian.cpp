#include "math/lambertian.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#include "math/nnls.h"

namespace relight::math {

void lambertian_terms(Vec3 l, double* out) {
  out[0] = l.x;
  out[1] = l.y;
  out[2] = l.z;
  out[3] = 1.0;
}

void fit_lambertian_pixel(const std::vector<Vec3>& dirs, const float* y,
                          const LambertianFitOptions& options, double* coeffs,
                          std::vector<int>& order) {
  const int n = static_cast<int>(dirs.size());
  assert(n >= 1);
  order.resize(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  auto sum = [&](int i) { return y[i * 3] + y[i * 3 + 1] + y[i * 3 + 2]; };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return sum(a) < sum(b); });
  int lo = static_cast<int>(std::floor(options.drop_dark * n));
  int hi = n - static_cast<int>(std::floor(options.drop_bright * n));
  while (hi - lo < kLambertianTerms && (lo > 0 || hi < n)) {
    if (lo > 0) --lo;
    if (hi - lo < kLambertianTerms && hi < n) ++hi;
  }
  double g[16] = {0}, h[12] = {0}, t[4];
  for (int s = lo; s < hi; ++s) {
    const int i = order[s];
    lambertian_terms(dirs[i], t);
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) g[a * 4 + b] += t[a] * t[b];
      for (int c = 0; c < 3; ++c) h[c * 4 + a] += t[a] * y[i * 3 + c];
    }
  }
  const double ridge = options.lambda * (g[0] + g[5] + g[10] + g[15]) / 4;
  for (int a = 0; a < 4; ++a) g[a * 4 + a] += ridge;
  g[15] += options.ambient_ridge * (hi - lo);
  std::vector<double> z;
  for (int c = 0; c < 3; ++c) {
    const bool ok = cholesky_solve(g, std::span<const double>(h + c * 4, 4), 4, z, 1e-15) &&
                    std::all_of(z.begin(), z.end(), [](double v) { return std::isfinite(v); });
    if (ok) {
      for (int a = 0; a < 4; ++a) coeffs[a * 3 + c] = z[a];
    } else {
      double mean = 0;
      for (int s = lo; s < hi; ++s) mean += y[order[s] * 3 + c];
      for (int a = 0; a < 3; ++a) coeffs[a * 3 + c] = 0.0;
      coeffs[3 * 3 + c] = hi > lo ? mean / (hi - lo) : 0.0;
    }
  }
}

double lambertian_value(const double* coeffs, int c, Vec3 l) {
  const double shade = coeffs[0 * 3 + c] * l.x + coeffs[1 * 3 + c] * l.y + coeffs[2 * 3 + c] * l.z;
  return std::max(0.0, shade) + coeffs[3 * 3 + c];
}

void quadratic_monomials(Vec3 n, double* out) {
  out[0] = n.x * n.x;
  out[1] = n.y * n.y;
  out[2] = n.x * n.y;
  out[3] = n.x * n.z;
  out[4] = n.y * n.z;
  out[5] = n.x;
  out[6] = n.y;
  out[7] = n.z;
  out[8] = 1.0;
}

void lambertian_relight_terms(double ax, double ay, double az, double b, double* out) {
  const double rho = std::sqrt(ax * ax + ay * ay + az * az);
  if (rho > 0) {
    quadratic_monomials({ax / rho, ay / rho, az / rho}, out);
    for (int m = 0; m < kQuadraticMonomials; ++m) out[m] *= rho;
  } else {
    std::fill(out, out + kQuadraticMonomials, 0.0);
  }
  out[kQuadraticMonomials] = b;
}

}  // namespace relight::math
