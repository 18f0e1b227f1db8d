#pragma once
/// A work queue over indices: `threads` workers take the next index from a shared counter
/// until [0, n) is done (items of unequal cost balance themselves). For stages, which may
/// not know the machine: threads <= 0 means hardware_concurrency(). The first exception thrown
/// by an item stops the others taking new items and is rethrown after every worker joined.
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

}  // namespace relight
