#pragma once
/// Principal component analysis for small bases (N <= a few hundred columns), done entirely on
/// N x N Gram matrices so that the pixel dimension is never expanded: the principal directions
/// of the columns of A (P x N, one column per lighting condition) are E = C V L^{-1/2}, where
/// C = A - mean column, and C^T C = V L V^T.
#include <span>
#include <vector>

namespace relight::math {

/// Eigen-decomposition of a symmetric n x n matrix (row-major) by cyclic Jacobi rotations.
struct SymmetricEigen {
  int n = 0;
  std::vector<double> values;   ///< eigenvalues, descending
  std::vector<double> vectors;  ///< n x n row-major; column j is the unit eigenvector of values[j]
};

/// Decomposes the symmetric matrix `a`; only its upper triangle is read. Converges to
/// off-diagonal norm <= 1e-14 of the Frobenius norm (or after 100 sweeps).
SymmetricEigen symmetric_eigen(std::span<const double> a, int n);

/// Normal equations of the PCA-space problem of the thesis's eq. 2.9,
/// min_x || E^T (A x - y) ||^2, expressed through G = A^T A (n x n) and h = A^T y only.
struct PcaNormalEquations {
  std::vector<double> g;            ///< n x n: (E^T A)^T (E^T A)
  std::vector<double> h;            ///< n: (E^T A)^T E^T y
  int components = 0;               ///< principal components kept
  std::vector<double> eigenvalues;  ///< of the centred Gram matrix C^T C, descending
};

/// Builds the PCA-space normal equations keeping at most `max_components` components
/// (<= 0: all) whose eigenvalue exceeds `rel_tol` times the largest. The mean column cancels
/// in E^T (A x - y), so the PCA problem sees the residual only inside the span of the centred
/// columns: it is blind to one direction of A's column space, which is why its minimiser can
/// jump under small changes of y (thesis fig. 5.29). With fewer than two columns, or all columns
/// equal, no component survives and g, h are zero.
PcaNormalEquations pca_normal_equations(std::span<const double> g, std::span<const double> h, int n,
                                        int max_components = 0, double rel_tol = 1e-10);

}  // namespace relight::math
