#pragma once
/// A minimal fork-join loop (the renderer, the HDR merge): splits [0, n) into contiguous chunks run on up
/// to hardware_concurrency() threads. Work items must be independent; results are the same for
/// any thread count because every item writes only its own outputs.
#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace relight {

/// Number of worker threads parallel_for uses (>= 1).
inline int worker_count() {
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(std::min(hw, 8u));
}

/// Calls body(begin, end) on disjoint chunks covering [0, n), in parallel. The first exception
/// thrown by any chunk is rethrown after all threads have joined.
template <typename Body>
void parallel_for(std::size_t n, std::size_t min_chunk, const Body& body) {
  const std::size_t threads =
      std::min<std::size_t>(static_cast<std::size_t>(worker_count()),
                            std::max<std::size_t>(1, n / std::max<std::size_t>(1, min_chunk)));
  if (threads <= 1) {
    if (n > 0) body(std::size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(threads);
  const std::size_t chunk = (n + threads - 1) / threads;
  for (std::size_t t = 0; t < threads; ++t) {
    const std::size_t begin = t * chunk;
    const std::size_t end = std::min(n, begin + chunk);
    if (begin >= end) break;
    pool.emplace_back([&, t, begin, end] {
      try {
        body(begin, end);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace relight
