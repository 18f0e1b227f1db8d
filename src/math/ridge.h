#pragma once
/// Regularised linear least squares for the fitted lighting bases (stages/fit_*): the ridge
/// (Tikhonov) pseudo-inverse of a small design matrix, shared by every pixel of a fit.
///
/// Regularisation, stated once: with A the m x n design matrix (rows = lights, columns =
/// basis terms) the fit minimises ||A c - y||^2 + lambda s ||c||^2, s = trace(A^T A) / n (the
/// mean squared column norm), so `lambda` is relative and scale-free; c = P y with
/// P = (A^T A + lambda s I)^-1 A^T.
#include <string>
#include <vector>

namespace relight::math {

/// The n x m row-major ridge pseudo-inverse P of the m x n row-major `a` with relative ridge
/// `lambda` >= 0 (file comment). The rank is checked first, without the ridge: when A^T A is
/// singular to 1e-9 of its largest diagonal (fewer lights than terms, or a degenerate
/// direction set such as every light in one plane) the result is empty and `why` (when not
/// null) says how many independent columns were found. Never returns NaN for finite input.
std::vector<double> ridge_pseudo_inverse(const std::vector<double>& a, int m, int n, double lambda,
                                         std::string* why = nullptr);

/// The numerical rank of the m x n row-major `a` (Cholesky with a 1e-9 relative pivot
/// threshold on A^T A, pivoting over the columns): the number of independent basis terms the
/// rows determine.
int design_rank(const std::vector<double>& a, int m, int n);

}  // namespace relight::math
