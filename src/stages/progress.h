#pragma once
/// Progress of a stage's long loop, through the stage context (StageIO::report; the executor
/// draws it: a bar on a terminal, plain lines otherwise, nothing with `run --quiet`). One line
/// in a stage: `StepProgress progress(io, n, "frame");` before the loop, `progress.step();`
/// after each item (from any thread): it reports "frame 12/360" and the fraction 12/360.
#include <atomic>
#include <cstddef>
#include <string>

#include "stages/stage.h"

namespace relight::stages {

class StepProgress {
 public:
  /// `total` items (>= 1 counted) named `unit`; `first`..`last` is the span of the stage's
  /// whole progress this loop covers (e.g. 0.5..1 for a second half).
  StepProgress(const StageIO& io, std::size_t total, std::string unit, double first = 0.0,
               double last = 1.0)
      : io_(io), total_(total == 0 ? 1 : total), unit_(std::move(unit)), first_(first),
        last_(last) {}
  /// One more item done (thread-safe).
  void step() {
    const std::size_t n = ++done_;
    io_.report(first_ + (last_ - first_) * static_cast<double>(n) / static_cast<double>(total_),
               unit_ + " " + std::to_string(n) + "/" + std::to_string(total_));
  }

 private:
  const StageIO& io_;
  std::size_t total_;
  std::string unit_;
  double first_, last_;
  std::atomic<std::size_t> done_{0};
};

}  // namespace relight::stages
