#pragma once
/// A small fork-join helper for the stages that share work out over threads themselves
/// (relight's tiles, the frames stage's encoding).
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace relight::stages {

/// Runs body(worker) for worker = 0 .. threads - 1, worker 0 on the calling thread, and
/// rethrows the first exception. The work must be shared out dynamically (the bodies pull
/// items from a counter): when a thread cannot be started, the others do its share.
template <typename Body>
void on_threads(int threads, const Body& body) {
  if (threads <= 1) {
    body(0);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  auto run = [&](int w) {
    try {
      body(w);
    } catch (...) {
      errors[static_cast<std::size_t>(w)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads) - 1);
  try {
    for (int w = 1; w < threads; ++w) pool.emplace_back(run, w);
  } catch (const std::system_error&) {
    // Fewer threads: the ones running share the work.
  }
  run(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace relight::stages
