#pragma once
/// Dense linear least squares for the small problems of the pipeline (tens to a few hundred
/// unknowns): a Cholesky solve of normal equations and the Lawson-Hanson active-set method for
/// non-negative least squares (NNLS), both in double precision. Matrices are row-major.
#include <span>
#include <vector>

namespace relight::math {

/// Solves G z = h for a symmetric positive definite n x n matrix G (row-major) by Cholesky.
/// Returns false (leaving `z` unspecified) when a pivot falls below `rel_tol` times the largest
/// diagonal entry, i.e. when G is singular or indefinite to working precision.
bool cholesky_solve(std::span<const double> g, std::span<const double> h, int n,
                    std::vector<double>& z, double rel_tol = 1e-13);

/// Outcome of an NNLS solve.
struct NnlsResult {
  std::vector<double> x;   ///< the minimiser, every entry >= 0
  int iterations = 0;      ///< outer iterations (variables that entered the passive set)
  bool converged = false;  ///< KKT conditions met within tolerance before the iteration limit
};

/// Lawson-Hanson NNLS on the normal equations: minimises x^T G x - 2 h^T x (that is
/// ||A x - b||^2 with G = A^T A, h = A^T b) subject to x >= 0. `ridge` >= 0 is added to the
/// diagonal of G (Tikhonov regularisation: with identical columns it makes the solution unique
/// and splits the weight evenly). Columns that are linearly dependent on the passive set are
/// kept at zero, so a rank-deficient G without ridge still yields a finite minimiser.
/// `max_iterations` <= 0 means 3 n. Never returns NaN when G and h are finite.
NnlsResult nnls_normal(std::span<const double> g, std::span<const double> h, int n,
                       double ridge = 0.0, int max_iterations = 0);

/// NNLS from the design matrix: A is m x n row-major, b has m entries.
NnlsResult nnls(std::span<const double> a, std::span<const double> b, int m, int n,
                double ridge = 0.0);

/// Forms G = A^T A (n x n) and h = A^T b from a row-major m x n matrix A.
void normal_equations(std::span<const double> a, std::span<const double> b, int m, int n,
                      std::vector<double>& g, std::vector<double>& h);

}  // namespace relight::math
