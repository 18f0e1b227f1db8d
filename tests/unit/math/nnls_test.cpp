// Tests of the dense least-squares tools: Cholesky, Lawson-Hanson NNLS and the PCA-space
// normal equations, each checked against an independent brute-force computation.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "math/nnls.h"
#include "math/pca.h"

using namespace relight::math;

namespace {

double objective(const std::vector<double>& g, const std::vector<double>& h,
                 const std::vector<double>& x) {
  const auto n = x.size();
  double f = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    f -= 2.0 * h[i] * x[i];
    for (std::size_t k = 0; k < n; ++k) f += x[i] * g[i * n + k] * x[k];
  }
  return f;
}

// The exact NNLS minimum by enumerating every support set (n is tiny).
double brute_force_nnls(const std::vector<double>& g, const std::vector<double>& h, int n) {
  double best = 0.0;  // x = 0
  for (int mask = 1; mask < (1 << n); ++mask) {
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
      if (mask & (1 << i)) idx.push_back(i);
    const auto p = idx.size();
    std::vector<double> gp(p * p), hp(p), z;
    for (std::size_t a = 0; a < p; ++a) {
      hp[a] = h[static_cast<std::size_t>(idx[a])];
      for (std::size_t b = 0; b < p; ++b)
        gp[a * p + b] = g[static_cast<std::size_t>(idx[a] * n + idx[b])];
    }
    if (!cholesky_solve(gp, hp, static_cast<int>(p), z)) continue;
    std::vector<double> x(static_cast<std::size_t>(n), 0.0);
    bool ok = true;
    for (std::size_t a = 0; a < p; ++a) {
      ok = ok && z[a] >= 0.0;
      x[static_cast<std::size_t>(idx[a])] = z[a];
    }
    if (ok) best = std::min(best, objective(g, h, x));
  }
  return best;
}

}  // namespace

TEST_CASE("cholesky_solve solves an SPD system and refuses a singular one") {
  const std::vector<double> g = {4, 2, 2, 3}, h = {2, 1};  // solution (0.5, 0)
  std::vector<double> z;
  REQUIRE(cholesky_solve(g, h, 2, z));
  CHECK(z[0] == doctest::Approx(0.5));
  CHECK(z[1] == doctest::Approx(0.0).epsilon(1e-12));
  const std::vector<double> singular = {1, 1, 1, 1};
  CHECK_FALSE(cholesky_solve(singular, h, 2, z));
}

TEST_CASE("nnls matches the brute-force optimum on random problems") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int m = 12, n = 5;
    std::vector<double> a(m * n), b(m);
    for (double& v : a) v = nd(rng);
    for (double& v : b) v = nd(rng);
    std::vector<double> g, h;
    normal_equations(a, b, m, n, g, h);
    const NnlsResult r = nnls_normal(g, h, n);
    CHECK(r.converged);
    for (double v : r.x) CHECK(v >= 0.0);
    CHECK(objective(g, h, r.x) == doctest::Approx(brute_force_nnls(g, h, n)).epsilon(1e-9));
  }
}

TEST_CASE("nnls recovers a non-negative exact solution") {
  // b = A x_true with x_true >= 0: the residual must vanish.
  const std::vector<double> a = {1, 0, 2, 0, 1, 1, 1, 1, 0, 3, 0, 1};  // 4 x 3
  const std::vector<double> x_true = {0.5, 0.0, 2.0};
  std::vector<double> b(4, 0.0);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) b[i] += a[i * 3 + k] * x_true[k];
  const NnlsResult r = nnls(a, b, 4, 3);
  for (int k = 0; k < 3; ++k) CHECK(r.x[k] == doctest::Approx(x_true[k]).epsilon(1e-10));
}

TEST_CASE("nnls on a rank-deficient basis (two identical conditions) stays finite") {
  // Columns 0 and 1 are identical; y = 2 * column 0.
  const std::vector<double> a = {1, 1, 0, 2, 2, 1, 0, 0, 1};  // 3 x 3
  const std::vector<double> b = {2, 4, 0};
  SUBCASE("without ridge: one of the twins carries the weight, the fit is exact") {
    const NnlsResult r = nnls(a, b, 3, 3);
    for (double v : r.x) CHECK(std::isfinite(v));
    CHECK(r.x[0] + r.x[1] == doctest::Approx(2.0).epsilon(1e-9));
    CHECK(r.x[2] == doctest::Approx(0.0).epsilon(1e-9));
  }
  SUBCASE("with a ridge: the twins share the weight evenly") {
    const NnlsResult r = nnls(a, b, 3, 3, 1e-8);
    CHECK(r.x[0] == doctest::Approx(r.x[1]).epsilon(1e-6));
    CHECK(r.x[0] + r.x[1] == doctest::Approx(2.0).epsilon(1e-6));
  }
}

TEST_CASE("nnls of an all-zero problem is zero, not NaN") {
  const std::vector<double> g(9, 0.0), h(3, 0.0);
  const NnlsResult r = nnls_normal(g, h, 3);
  for (double v : r.x) CHECK(v == 0.0);
}

TEST_CASE("symmetric_eigen reconstructs the matrix with orthonormal vectors") {
  const std::vector<double> a = {4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 1};
  const SymmetricEigen e = symmetric_eigen(a, 3);
  CHECK(e.values[0] >= e.values[1]);
  CHECK(e.values[1] >= e.values[2]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double rec = 0.0, orth = 0.0;
      for (int k = 0; k < 3; ++k) {
        rec += e.vectors[i * 3 + k] * e.values[k] * e.vectors[j * 3 + k];
        orth += e.vectors[k * 3 + i] * e.vectors[k * 3 + j];
      }
      CHECK(rec == doctest::Approx(a[i * 3 + j]).epsilon(1e-12));
      CHECK(orth == doctest::Approx(i == j ? 1.0 : 0.0).epsilon(1e-12));
    }
}

TEST_CASE("pca_normal_equations equal the explicit pixel-space projection") {
  // Build A (P x N) and y, compute the principal directions E explicitly in pixel space by
  // Gram-Schmidt-free means (eigenvectors of C^T C mapped through C), and compare.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int p = 30, n = 4;
  std::vector<double> a(p * n), y(p);
  for (double& v : a) v = ud(rng);
  for (double& v : y) v = ud(rng);
  std::vector<double> g, h;
  normal_equations(a, y, p, n, g, h);
  const PcaNormalEquations pca = pca_normal_equations(g, h, n);
  CHECK(pca.components == n - 1);  // centring removes one dimension
  // Explicit: C = A - mean column; E = C V L^-1/2; B = E^T A; c = E^T y.
  std::vector<double> mean(p, 0.0), c(p * n);
  for (int i = 0; i < p; ++i)
    for (int k = 0; k < n; ++k) mean[i] += a[i * n + k] / n;
  for (int i = 0; i < p; ++i)
    for (int k = 0; k < n; ++k) c[i * n + k] = a[i * n + k] - mean[i];
  std::vector<double> ctc(n * n, 0.0);
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) ctc[j * n + k] += c[i * n + j] * c[i * n + k];
  const SymmetricEigen e = symmetric_eigen(ctc, n);
  std::vector<double> bmat, cvec;  // components x n, components
  for (int r = 0; r < pca.components; ++r) {
    std::vector<double> er(p, 0.0);  // column r of E
    for (int i = 0; i < p; ++i)
      for (int k = 0; k < n; ++k) er[i] += c[i * n + k] * e.vectors[k * n + r];
    for (double& v : er) v /= std::sqrt(e.values[r]);
    double norm = 0.0;
    for (double v : er) norm += v * v;
    CHECK(norm == doctest::Approx(1.0).epsilon(1e-9));  // E has orthonormal columns
    for (int k = 0; k < n; ++k) {
      double s = 0.0;
      for (int i = 0; i < p; ++i) s += er[i] * a[i * n + k];
      bmat.push_back(s);
    }
    double s = 0.0;
    for (int i = 0; i < p; ++i) s += er[i] * y[i];
    cvec.push_back(s);
  }
  for (int i = 0; i < n; ++i) {
    double hh = 0.0;
    for (int r = 0; r < pca.components; ++r) hh += bmat[r * n + i] * cvec[r];
    CHECK(pca.h[i] == doctest::Approx(hh).epsilon(1e-9));
    for (int j = 0; j < n; ++j) {
      double gg = 0.0;
      for (int r = 0; r < pca.components; ++r) gg += bmat[r * n + i] * bmat[r * n + j];
      CHECK(pca.g[i * n + j] == doctest::Approx(gg).epsilon(1e-9));
    }
  }
}
