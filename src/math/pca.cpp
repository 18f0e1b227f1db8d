#include "math/pca.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <numeric>

namespace relight::math {

SymmetricEigen symmetric_eigen(std::span<const double> a_in, int n) {
  assert(n >= 0 && static_cast<int>(a_in.size()) >= n * n);
  const auto un = static_cast<std::size_t>(n);
  std::vector<double> a(un * un);
  for (std::size_t i = 0; i < un; ++i)
    for (std::size_t j = 0; j < un; ++j)
      a[i * un + j] = i <= j ? a_in[i * un + j] : a_in[j * un + i];
  std::vector<double> v(un * un, 0.0);
  for (std::size_t i = 0; i < un; ++i) v[i * un + i] = 1.0;
  double frob = 0.0;
  for (double x : a) frob += x * x;
  frob = std::sqrt(frob);
  for (int sweep = 0; sweep < 100 && frob > 0.0; ++sweep) {
    double off = 0.0;
    for (std::size_t p = 0; p < un; ++p)
      for (std::size_t q = p + 1; q < un; ++q) off += a[p * un + q] * a[p * un + q];
    if (std::sqrt(2.0 * off) <= 1e-14 * frob) break;
    for (std::size_t p = 0; p < un; ++p)
      for (std::size_t q = p + 1; q < un; ++q) {
        const double apq = a[p * un + q];
        if (apq == 0.0) continue;
        const double theta = (a[q * un + q] - a[p * un + p]) / (2.0 * apq);
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1.0 / std::sqrt(t * t + 1), s = t * c;
        for (std::size_t k = 0; k < un; ++k) {  // columns p, q
          const double akp = a[k * un + p], akq = a[k * un + q];
          a[k * un + p] = c * akp - s * akq;
          a[k * un + q] = s * akp + c * akq;
        }
        for (std::size_t k = 0; k < un; ++k) {  // rows p, q
          const double apk = a[p * un + k], aqk = a[q * un + k];
          a[p * un + k] = c * apk - s * aqk;
          a[q * un + k] = s * apk + c * aqk;
        }
        for (std::size_t k = 0; k < un; ++k) {
          const double vkp = v[k * un + p], vkq = v[k * un + q];
          v[k * un + p] = c * vkp - s * vkq;
          v[k * un + q] = s * vkp + c * vkq;
        }
      }
  }
  std::vector<std::size_t> order(un);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t x, std::size_t y) { return a[x * un + x] > a[y * un + y]; });
  SymmetricEigen e;
  e.n = n;
  e.values.resize(un);
  e.vectors.resize(un * un);
  for (std::size_t j = 0; j < un; ++j) {
    e.values[j] = a[order[j] * un + order[j]];
    for (std::size_t k = 0; k < un; ++k) e.vectors[k * un + j] = v[k * un + order[j]];
  }
  return e;
}

PcaNormalEquations pca_normal_equations(std::span<const double> g, std::span<const double> h, int n,
                                        int max_components, double rel_tol) {
  const auto un = static_cast<std::size_t>(n);
  PcaNormalEquations out;
  out.g.assign(un * un, 0.0);
  out.h.assign(un, 0.0);
  if (n < 2) return out;
  // M = C^T A = G - 1 (1^T G) / n ;  C^T C = M - (M 1) 1^T / n ;  C^T y = h - 1 (1^T h) / n.
  std::vector<double> colmean(un, 0.0), m(un * un), ctc(un * un), cty(un);
  for (std::size_t i = 0; i < un; ++i)
    for (std::size_t j = 0; j < un; ++j) colmean[j] += g[i * un + j] / n;
  for (std::size_t i = 0; i < un; ++i)
    for (std::size_t j = 0; j < un; ++j) m[i * un + j] = g[i * un + j] - colmean[j];
  for (std::size_t i = 0; i < un; ++i) {
    double rowmean = 0.0;
    for (std::size_t k = 0; k < un; ++k) rowmean += m[i * un + k] / n;
    for (std::size_t j = 0; j < un; ++j) ctc[i * un + j] = m[i * un + j] - rowmean;
  }
  const double hmean = std::accumulate(h.begin(), h.begin() + n, 0.0) / n;
  for (std::size_t i = 0; i < un; ++i) cty[i] = h[i] - hmean;
  const SymmetricEigen eig = symmetric_eigen(ctc, n);
  out.eigenvalues = eig.values;
  const double lmax = eig.values.empty() ? 0.0 : eig.values[0];
  const std::size_t limit =
      max_components > 0 ? std::min(un, static_cast<std::size_t>(max_components)) : un;
  // Rows of B = L^{-1/2} V^T M and c = L^{-1/2} V^T C^T y, accumulated into B^T B and B^T c.
  std::vector<double> b(un);
  for (std::size_t r = 0; r < limit; ++r) {
    const double lam = eig.values[r];
    if (!(lam > rel_tol * lmax) || !(lmax > 0.0)) break;
    const double inv = 1.0 / std::sqrt(lam);
    double c = 0.0;
    for (std::size_t j = 0; j < un; ++j) {
      double s = 0.0;
      for (std::size_t k = 0; k < un; ++k) s += eig.vectors[k * un + r] * m[k * un + j];
      b[j] = s * inv;
    }
    for (std::size_t k = 0; k < un; ++k) c += eig.vectors[k * un + r] * cty[k];
    c *= inv;
    for (std::size_t i = 0; i < un; ++i) {
      out.h[i] += b[i] * c;
      for (std::size_t j = 0; j < un; ++j) out.g[i * un + j] += b[i] * b[j];
    }
    ++out.components;
  }
  return out;
}

}  // namespace relight::math
