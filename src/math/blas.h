#pragma once
/// A thin, typed wrapper over the BLAS the project links (OpenBLAS, cblas). Only what the
/// pipeline needs: single-precision matrix products on row-major matrices with strides, so a
/// caller can multiply sub-blocks (e.g. one colour plane of a channel-planar stack) in place.
#include <cstddef>
#include <string>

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

/// While alive, BLAS products run single-threaded, each on its caller's thread: for callers
/// that run their own threads over many small independent products (relighting's pixel tiles),
/// where the BLAS's own threads would synchronise on every product and spin between them.
/// threads() is the thread count the BLAS had before (what such a caller should use). Scopes
/// may nest and overlap across threads (the executor runs stages concurrently): the BLAS
/// thread count is process-wide state of the library, so the scopes are counted and the
/// count the first one saw is restored when the last one ends.
class BlasSingleThreadScope {
 public:
  BlasSingleThreadScope();
  ~BlasSingleThreadScope();
  BlasSingleThreadScope(const BlasSingleThreadScope&) = delete;
  BlasSingleThreadScope& operator=(const BlasSingleThreadScope&) = delete;
  /// The BLAS thread count before the first active scope (>= 1).
  int threads() const { return threads_; }

 private:
  int threads_ = 1;
};

/// The kernel family OpenBLAS picked when it loaded (e.g. "Zen", "Haswell", "SkylakeX").
std::string blas_core_name();

/// The environment variable that records that relight-pipeline itself chose the OpenBLAS core
/// type (see openblas_coretype_to_choose); its value is the choice.
inline constexpr const char* kChosenCoretypeVariable = "RELIGHT_CHOSEN_OPENBLAS_CORETYPE";

/// The OPENBLAS_CORETYPE this process should be restarted with, or "" to keep what it has.
/// OpenBLAS builds with DYNAMIC_ARCH (Debian's 0.3.21) treat AMD Zen 4 as Zen and run its
/// AVX2 (Haswell) kernels, although the CPU has AVX-512; the SkylakeX kernels are about 20%
/// faster there. So: "SkylakeX" when the CPU has AVX-512 F, BW, DQ and VL, the user has not set
/// OPENBLAS_CORETYPE, and OpenBLAS did not already pick an AVX-512 kernel; else "". The core
/// type is read only when libopenblas loads, before main, hence a restart (main re-executes
/// itself once with the variable set: relight-pipeline's main.cpp).
std::string openblas_coretype_to_choose();

/// One line for debug logs: the BLAS kernel, its thread count and who chose the core type.
std::string blas_description();

}  // namespace relight::math
