#pragma once
/// A thin, typed wrapper over the BLAS the project links (OpenBLAS, cblas). Only what the
/// pipeline needs: single-precision matrix products on row-major matrices with strides, so a
/// caller can multiply sub-blocks (e.g. one colour plane of a channel-planar stack) in place.
#include <cstddef>

namespace relight::math {

/// C = alpha * A * B + beta * C for row-major matrices: A is m x k, B is k x n, C is m x n;
/// `lda`, `ldb`, `ldc` are the distances in elements between the starts of consecutive rows
/// (>= the row length). Runs on OpenBLAS with its configured thread count. Sizes must fit in
/// the BLAS integer type (32-bit): a programming error otherwise (asserted).
void gemm_f32(int m, int n, int k, float alpha, const float* a, std::ptrdiff_t lda, const float* b,
              std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc);

/// The number of threads the BLAS uses for one product.
int blas_thread_count();

/// Sets the number of threads the BLAS uses (>= 1; asserted). Process-wide BLAS setting:
/// meant for the command line (benchmarks), not for stages.
void set_blas_thread_count(int threads);

}  // namespace relight::math
