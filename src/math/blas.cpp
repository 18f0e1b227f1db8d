#include "math/blas.h"

#include <cblas.h>

#include <algorithm>
#include <cassert>
#include <cstdlib>
#include <limits>
#include <mutex>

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

namespace {

/// The counted BlasSingleThreadScope state: the library's thread count is process-wide, so
/// this mirror of it is too (guarded by its mutex).
struct SingleThreadScopes {
  std::mutex mutex;
  int active = 0;
  int saved = 1;
};

SingleThreadScopes& single_thread_scopes() {
  static SingleThreadScopes s;
  return s;
}

}  // namespace

BlasSingleThreadScope::BlasSingleThreadScope() {
  SingleThreadScopes& s = single_thread_scopes();
  const std::lock_guard<std::mutex> lock(s.mutex);
  if (s.active++ == 0) {
    s.saved = std::max(1, openblas_get_num_threads());
    if (s.saved > 1) openblas_set_num_threads(1);
  }
  threads_ = s.saved;
}

BlasSingleThreadScope::~BlasSingleThreadScope() {
  SingleThreadScopes& s = single_thread_scopes();
  const std::lock_guard<std::mutex> lock(s.mutex);
  if (--s.active == 0 && s.saved > 1) openblas_set_num_threads(s.saved);
}

std::string blas_core_name() {
  const char* name = openblas_get_corename();
  return name ? std::string(name) : std::string("unknown");
}

namespace {

bool cpu_has_avx512_fbwdqvl() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
  return false;
#endif
}

bool avx512_core(const std::string& name) {
  std::string lower;
  for (char c : name) lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  for (const char* n : {"skylakex", "cooperlake", "sapphirerapids"})
    if (lower == n) return true;
  return false;
}

}  // namespace

std::string openblas_coretype_to_choose() {
  if (std::getenv("OPENBLAS_CORETYPE") != nullptr) return "";
  if (!cpu_has_avx512_fbwdqvl()) return "";
  if (avx512_core(blas_core_name())) return "";
  return "SkylakeX";
}

std::string blas_description() {
  std::string s =
      "OpenBLAS core " + blas_core_name() + ", " + std::to_string(blas_thread_count()) + " threads";
  const char* chosen = std::getenv(kChosenCoretypeVariable);
  const char* user = std::getenv("OPENBLAS_CORETYPE");
  if (chosen && user && std::string(chosen) == user)
    s += std::string(", OPENBLAS_CORETYPE=") + user +
         " chosen by relight-pipeline for this AVX-512 CPU (set OPENBLAS_CORETYPE to override)";
  else if (user)
    s += std::string(", OPENBLAS_CORETYPE=") + user + " from the environment";
  return s;
}

}  // namespace relight::math
