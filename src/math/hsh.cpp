#include "math/hsh.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "math/sphere.h"

namespace relight::math {

namespace {

double factorial(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}

/// Associated Legendre P_l^m(x), m >= 0, with the Condon-Shortley phase (standard recurrence).
double legendre(int l, int m, double x) {
  double pmm = 1.0;
  if (m > 0) {
    const double s = std::sqrt(std::max(0.0, (1.0 - x) * (1.0 + x)));
    double f = 1.0;
    for (int i = 1; i <= m; ++i) {
      pmm *= -f * s;
      f += 2.0;
    }
  }
  if (l == m) return pmm;
  double pmm1 = x * (2 * m + 1) * pmm;
  if (l == m + 1) return pmm1;
  double pll = 0;
  for (int ll = m + 2; ll <= l; ++ll) {
    pll = ((2 * ll - 1) * x * pmm1 - (ll + m - 1) * pmm) / (ll - m);
    pmm = pmm1;
    pmm1 = pll;
  }
  return pll;
}

}  // namespace

void hsh_eval(int order, Vec3 l, double* out) {
  assert(order >= 0 && order <= 6);
  const double cos_t = std::clamp(l.z, 0.0, 1.0);
  const double x = 2.0 * cos_t - 1.0;
  const double phi = (l.x == 0.0 && l.y == 0.0) ? 0.0 : std::atan2(l.y, l.x);
  int t = 0;
  for (int ll = 0; ll <= order; ++ll)
    for (int m = -ll; m <= ll; ++m) {
      const int am = std::abs(m);
      const double k = std::sqrt((2 * ll + 1) * factorial(ll - am) / (kTwoPi * factorial(ll + am)));
      const double p = legendre(ll, am, x);
      if (m == 0)
        out[t++] = k * p;
      else if (m > 0)
        out[t++] = std::sqrt(2.0) * k * std::cos(m * phi) * p;
      else
        out[t++] = std::sqrt(2.0) * k * std::sin(am * phi) * p;
    }
}

}  // namespace relight::math
