#pragma once
/// Parallel loops for stages, the renderer and the HDR merge (no global state: threads live
/// for one call).
///
/// A work queue over indices: `threads` workers take the next index from a shared counter
/// until [0, n) is done (items of unequal cost balance themselves). For stages, which may
/// not know the machine: threads <= 0 means hardware_concurrency(). The first exception thrown
/// by an item stops the others taking new items and is rethrown after every worker joined.
///
/// A minimal fork-join loop (the renderer, the HDR merge): splits [0, n) into contiguous chunks run on up
/// to hardware_concurrency() threads. Work items must be independent; results are the same for
/// any thread count because every item writes only its own outputs.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace relight {

/// Worker threads for `threads` (<= 0: the hardware's), at most `n` and at least 1.
inline int worker_threads(int threads, std::size_t n) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(threads, n)));
}

/// Calls item(i, worker) for every i in [0, n), worker in [0, threads): see the file comment.
template <typename Item>
void for_each_index(std::size_t n, int threads, const Item& item) {
  const int t = worker_threads(threads, n);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int worker) {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n || failed.load()) return;
      try {
        item(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> g(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
    }
  };
  if (t == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int w = 0; w < t; ++w) pool.emplace_back(work, w);
    for (auto& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
}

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
