#include "math/nnls.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <limits>

namespace relight::math {

bool cholesky_solve(std::span<const double> g, std::span<const double> h, int n,
                    std::vector<double>& z, double rel_tol) {
  assert(static_cast<int>(g.size()) >= n * n && static_cast<int>(h.size()) >= n);
  const auto un = static_cast<std::size_t>(n);
  std::vector<double> l(un * un, 0.0);
  double max_diag = 0.0;
  for (int i = 0; i < n; ++i) max_diag = std::max(max_diag, std::abs(g[i * un + i]));
  if (!(max_diag > 0.0) || !std::isfinite(max_diag)) return false;
  const double tol = rel_tol * max_diag;
  for (std::size_t j = 0; j < un; ++j) {
    double d = g[j * un + j];
    for (std::size_t k = 0; k < j; ++k) d -= l[j * un + k] * l[j * un + k];
    if (!(d > tol)) return false;
    const double ljj = std::sqrt(d);
    l[j * un + j] = ljj;
    for (std::size_t i = j + 1; i < un; ++i) {
      double s = g[i * un + j];
      for (std::size_t k = 0; k < j; ++k) s -= l[i * un + k] * l[j * un + k];
      l[i * un + j] = s / ljj;
    }
  }
  z.assign(h.begin(), h.begin() + n);
  for (std::size_t i = 0; i < un; ++i) {  // forward: L y = h
    double s = z[i];
    for (std::size_t k = 0; k < i; ++k) s -= l[i * un + k] * z[k];
    z[i] = s / l[i * un + i];
  }
  for (std::size_t i = un; i-- > 0;) {  // backward: L^T z = y
    double s = z[i];
    for (std::size_t k = i + 1; k < un; ++k) s -= l[k * un + i] * z[k];
    z[i] = s / l[i * un + i];
  }
  return true;
}

namespace {

// Solves the passive-set subproblem G[P,P] z = h[P]; false when G[P,P] is singular.
bool solve_passive(std::span<const double> g, std::span<const double> h, int n,
                   const std::vector<int>& passive, double ridge, std::vector<double>& z) {
  const auto p = passive.size();
  std::vector<double> gp(p * p), hp(p);
  for (std::size_t a = 0; a < p; ++a) {
    hp[a] = h[static_cast<std::size_t>(passive[a])];
    for (std::size_t b = 0; b < p; ++b)
      gp[a * p + b] = g[static_cast<std::size_t>(passive[a]) * n + passive[b]];
    gp[a * p + a] += ridge;
  }
  std::vector<double> zp;
  if (!cholesky_solve(gp, hp, static_cast<int>(p), zp, 1e-12)) return false;
  z.assign(static_cast<std::size_t>(n), 0.0);
  for (std::size_t a = 0; a < p; ++a) z[static_cast<std::size_t>(passive[a])] = zp[a];
  return true;
}

}  // namespace

NnlsResult nnls_normal(std::span<const double> g, std::span<const double> h, int n, double ridge,
                       int max_iterations) {
  assert(n >= 0 && ridge >= 0.0);
  const auto un = static_cast<std::size_t>(n);
  NnlsResult r;
  r.x.assign(un, 0.0);
  if (n == 0) {
    r.converged = true;
    return r;
  }
  if (max_iterations <= 0) max_iterations = 3 * n;
  double scale = 0.0;
  for (std::size_t i = 0; i < un; ++i)
    scale = std::max({scale, std::abs(g[i * un + i]) + ridge, std::abs(h[i])});
  if (!(scale > 0.0) || !std::isfinite(scale)) {  // G = 0 and h = 0: x = 0 is optimal
    r.converged = std::isfinite(scale);
    return r;
  }
  std::vector<char> in_passive(un, 0), dependent(un, 0);
  std::vector<int> passive;
  std::vector<double> w(un), z;
  auto gradient = [&] {  // w = h - (G + ridge I) x: minus half the gradient
    for (std::size_t i = 0; i < un; ++i) {
      double s = h[i] - ridge * r.x[i];
      for (std::size_t k = 0; k < un; ++k) s -= g[i * un + k] * r.x[k];
      w[i] = s;
    }
  };
  const double tol = 1e-11 * scale;
  while (r.iterations < max_iterations) {
    gradient();
    int best = -1;
    double best_w = tol;
    for (std::size_t i = 0; i < un; ++i)
      if (!in_passive[i] && !dependent[i] && w[i] > best_w) {
        best_w = w[i];
        best = static_cast<int>(i);
      }
    if (best < 0) {
      r.converged = true;
      break;
    }
    ++r.iterations;
    passive.push_back(best);
    in_passive[static_cast<std::size_t>(best)] = 1;
    for (;;) {
      if (!solve_passive(g, h, n, passive, ridge, z)) {
        // The new column lies in the span of the passive ones: it cannot lower the residual.
        passive.pop_back();
        in_passive[static_cast<std::size_t>(best)] = 0;
        dependent[static_cast<std::size_t>(best)] = 1;
        break;
      }
      bool feasible = true;
      for (int i : passive) feasible = feasible && z[static_cast<std::size_t>(i)] > 0.0;
      if (feasible) {
        r.x = z;
        std::fill(dependent.begin(), dependent.end(), 0);
        break;
      }
      double alpha = std::numeric_limits<double>::infinity();
      for (int i : passive) {
        const auto ui = static_cast<std::size_t>(i);
        if (z[ui] <= 0.0) alpha = std::min(alpha, r.x[ui] / (r.x[ui] - z[ui]));
      }
      for (std::size_t i = 0; i < un; ++i) r.x[i] += alpha * (z[i] - r.x[i]);
      std::vector<int> keep;
      for (int i : passive) {
        const auto ui = static_cast<std::size_t>(i);
        if (r.x[ui] > 1e-15 * scale) {
          keep.push_back(i);
        } else {
          r.x[ui] = 0.0;
          in_passive[ui] = 0;
        }
      }
      passive.swap(keep);
      if (passive.empty()) break;
    }
  }
  for (double& v : r.x)
    if (!(v > 0.0) || !std::isfinite(v)) v = 0.0;
  return r;
}

void normal_equations(std::span<const double> a, std::span<const double> b, int m, int n,
                      std::vector<double>& g, std::vector<double>& h) {
  const auto um = static_cast<std::size_t>(m), un = static_cast<std::size_t>(n);
  g.assign(un * un, 0.0);
  h.assign(un, 0.0);
  for (std::size_t row = 0; row < um; ++row) {
    const double* ar = a.data() + row * un;
    for (std::size_t i = 0; i < un; ++i) {
      if (ar[i] == 0.0) continue;
      h[i] += ar[i] * b[row];
      for (std::size_t k = i; k < un; ++k) g[i * un + k] += ar[i] * ar[k];
    }
  }
  for (std::size_t i = 0; i < un; ++i)
    for (std::size_t k = 0; k < i; ++k) g[i * un + k] = g[k * un + i];
}

NnlsResult nnls(std::span<const double> a, std::span<const double> b, int m, int n, double ridge) {
  std::vector<double> g, h;
  normal_equations(a, b, m, n, g, h);
  return nnls_normal(g, h, n, ridge);
}

}  // namespace relight::math
