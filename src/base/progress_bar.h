#pragma once
/// A progress reporter for one long task outside the executor (benchmarks; the executor's
/// StatusPrinter draws its nodes' progress with the same bar text): a bar redrawn in place on a
/// terminal, plain "label 25% what" lines at most every quarter (and no more than one per
/// second) otherwise, nothing when quiet. Not global state: whoever runs the task makes one and
/// hands it (or its update function) to the code that reports. Thread-safe.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace relight {

/// "[######..................]" for `fraction` (clamped to [0, 1]) in `width` cells.
std::string progress_bar_text(double fraction, int width = 24);

class ProgressBar {
 public:
  /// Reports on `out` (not owned) as `label`; `tty` redraws one line, `quiet` prints nothing.
  ProgressBar(std::FILE* out, std::string label, bool tty, bool quiet);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  /// Progress in [0, 1] with a short label ("image 12/64"); rate-limited.
  void update(double fraction, const std::string& what);
  /// Clears the bar (terminal); further updates start a new one.
  void finish();

 private:
  std::FILE* out_;
  std::string label_;
  bool tty_, quiet_, live_ = false;
  int last_quarter_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_{}, last_line_{};
  std::mutex mutex_;
};

}  // namespace relight
