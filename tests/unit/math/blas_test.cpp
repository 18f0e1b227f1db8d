#include "math/blas.h"

#include <doctest/doctest.h>

#include <vector>

using namespace relight;

TEST_CASE("blas: single-thread scopes nest and restore the thread count") {
  const int before = math::blas_thread_count();
  {
    const math::BlasSingleThreadScope outer;
    CHECK(outer.threads() == before);
    CHECK(math::blas_thread_count() == 1);
    {
      const math::BlasSingleThreadScope inner;
      CHECK(inner.threads() == before);
      CHECK(math::blas_thread_count() == 1);
    }
    CHECK(math::blas_thread_count() == 1);
  }
  CHECK(math::blas_thread_count() == before);
}

TEST_CASE("blas: products inside a single-thread scope equal those outside") {
  // 3 x 2 times 2 x 4 with strides, by hand.
  const std::vector<float> a = {1, 2, 0, 3, 4, 0, 5, 6, 0};           // lda 3
  const std::vector<float> b = {1, 0, 2, 0, 1, 0, 0, 1, 1, 1, 0, 0};  // ldb 6 (4 used)
  std::vector<float> c(3 * 4, -1.0f), d(3 * 4, -1.0f);
  math::gemm_f32(3, 4, 2, 1.0f, a.data(), 3, b.data(), 6, 0.0f, c.data(), 4);
  {
    const math::BlasSingleThreadScope single;
    math::gemm_f32(3, 4, 2, 1.0f, a.data(), 3, b.data(), 6, 0.0f, d.data(), 4);
  }
  const std::vector<float> expected = {1, 2, 4, 2, 3, 4, 10, 4, 5, 6, 16, 6};
  CHECK(c == expected);
  CHECK(d == expected);
}
