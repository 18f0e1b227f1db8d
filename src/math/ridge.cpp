#include "math/ridge.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "math/nnls.h"

namespace relight::math {

namespace {

std::vector<double> gram(const std::vector<double>& a, int m, int n) {
  std::vector<double> g(static_cast<std::size_t>(n) * n, 0.0);
  for (int r = 0; r < m; ++r)
    for (int i = 0; i < n; ++i) {
      const double ai = a[static_cast<std::size_t>(r) * n + i];
      if (ai == 0.0) continue;
      for (int j = 0; j < n; ++j) g[static_cast<std::size_t>(i) * n + j] += ai * a[r * n + j];
    }
  return g;
}

}  // namespace

int design_rank(const std::vector<double>& a, int m, int n) {
  assert(a.size() == static_cast<std::size_t>(m) * n);
  std::vector<double> g = gram(a, m, n);
  double top = 0;
  for (int i = 0; i < n; ++i) top = std::max(top, g[static_cast<std::size_t>(i) * n + i]);
  if (!(top > 0)) return 0;
  // Outer-product Cholesky with diagonal pivoting: the rank is the number of pivots above
  // the threshold.
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  int rank = 0;
  for (int step = 0; step < n; ++step) {
    int p = -1;
    double best = 1e-9 * top;
    for (int i = 0; i < n; ++i)
      if (!used[i] && g[static_cast<std::size_t>(i) * n + i] > best) {
        best = g[static_cast<std::size_t>(i) * n + i];
        p = i;
      }
    if (p < 0) break;
    used[p] = true;
    ++rank;
    const double piv = g[static_cast<std::size_t>(p) * n + p];
    for (int i = 0; i < n; ++i) {
      if (used[i]) continue;
      const double f = g[static_cast<std::size_t>(i) * n + p] / piv;
      for (int j = 0; j < n; ++j)
        if (!used[j])
          g[static_cast<std::size_t>(i) * n + j] -= f * g[static_cast<std::size_t>(p) * n + j];
    }
  }
  return rank;
}

std::vector<double> ridge_pseudo_inverse(const std::vector<double>& a, int m, int n, double lambda,
                                         std::string* why) {
  assert(lambda >= 0 && a.size() == static_cast<std::size_t>(m) * n);
  const int rank = design_rank(a, m, n);
  if (rank < n) {
    if (why)
      *why = fmt::format("the {} light direction{} determine only {} of the {} basis terms", m,
                         m == 1 ? "" : "s", rank, n);
    return {};
  }
  std::vector<double> g = gram(a, m, n);
  double trace = 0;
  for (int i = 0; i < n; ++i) trace += g[static_cast<std::size_t>(i) * n + i];
  const double ridge = lambda * trace / n;
  for (int i = 0; i < n; ++i) g[static_cast<std::size_t>(i) * n + i] += ridge;
  // P = G^-1 A^T, one column of A^T (one light) at a time.
  std::vector<double> p(static_cast<std::size_t>(n) * m), h(static_cast<std::size_t>(n)), z;
  for (int r = 0; r < m; ++r) {
    for (int i = 0; i < n; ++i) h[i] = a[static_cast<std::size_t>(r) * n + i];
    if (!cholesky_solve(g, h, n, z, 1e-15)) {
      if (why) *why = fmt::format("the normal equations of the {} lights are singular", m);
      return {};
    }
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i) * m + r] = z[i];
  }
  return p;
}

}  // namespace relight::math
