#include "math/blas.h"

#include <cblas.h>

#include <cassert>
#include <limits>

namespace relight::math {

void gemm_f32(int m, int n, int k, float alpha, const float* a, std::ptrdiff_t lda, const float* b,
              std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc) {
  assert(m >= 0 && n >= 0 && k >= 0);
  assert(lda >= k && ldb >= n && ldc >= n);
  constexpr auto kMax = static_cast<std::ptrdiff_t>(std::numeric_limits<blasint>::max());
  assert(lda <= kMax && ldb <= kMax && ldc <= kMax);
  (void)kMax;
  if (m == 0 || n == 0) return;
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, m, n, k, alpha, a,
              static_cast<blasint>(lda), b, static_cast<blasint>(ldb), beta, c,
              static_cast<blasint>(ldc));
}

int blas_thread_count() { return openblas_get_num_threads(); }

void set_blas_thread_count(int threads) {
  assert(threads >= 1);
  openblas_set_num_threads(threads);
}

}  // namespace relight::math
