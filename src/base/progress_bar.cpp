#include "base/progress_bar.h"

#include <fmt/format.h>

#include <algorithm>

namespace relight {

std::string progress_bar_text(double fraction, int width) {
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  std::string bar = "[";
  bar.append(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(width - filled), '.');
  return bar + "]";
}

ProgressBar::ProgressBar(std::FILE* out, std::string label, bool tty, bool quiet)
    : out_(out),
      label_(std::move(label)),
      tty_(tty),
      quiet_(quiet),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double fraction, const std::string& what) {
  if (quiet_) return;
  std::lock_guard<std::mutex> g(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const double secs = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    if (live_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    std::fputs(fmt::format("\r\x1b[K{} {} {:3.0f}% {} {:.1f}s", label_,
                           progress_bar_text(fraction), 100 * fraction, what, secs)
                   .c_str(),
               out_);
    std::fflush(out_);
    live_ = true;
    return;
  }
  const int quarter = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 4);
  if (quarter > last_quarter_ && now - last_line_ >= std::chrono::seconds(1)) {
    last_quarter_ = quarter;
    last_line_ = now;
    std::fputs(fmt::format("{} {:.0f}% {} {:.1f}s\n", label_, 100 * fraction, what, secs).c_str(),
               out_);
    std::fflush(out_);
  }
}

void ProgressBar::finish() {
  std::lock_guard<std::mutex> g(mutex_);
  if (tty_ && live_) {
    std::fputs("\r\x1b[K", out_);
    std::fflush(out_);
  }
  live_ = false;
  last_quarter_ = 0;
  start_ = std::chrono::steady_clock::now();
}

}  // namespace relight
