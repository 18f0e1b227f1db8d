#include "core/status_printer.h"

#include <fmt/format.h>

#include <algorithm>

#include "base/progress_bar.h"

namespace relight::core {

namespace {
std::string format_seconds(double s) { return fmt::format("{:.1f}s", s); }
}  // namespace

StatusPrinter::StatusPrinter(std::FILE* out, bool tty, int total, bool quiet)
    : out_(out), tty_(tty && !quiet), total_(total), quiet_(quiet) {}

std::string StatusPrinter::counter() const {
  return fmt::format("[{}/{}]", finished_, std::max(finished_, total_ - not_run_));
}

void StatusPrinter::clear_live() {
  if (tty_ && live_) {
    std::fputs("\r\x1b[K", out_);
    live_ = false;
  }
}

void StatusPrinter::draw_live() {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  const Running* best = nullptr;
  std::string best_id;
  for (const auto& [id, r] : running_)
    if (r.fraction >= 0 && now - r.start > std::chrono::milliseconds(500) &&
        (best == nullptr || r.start < best->start)) {
      best = &r;
      best_id = id;
    }
  clear_live();
  if (best == nullptr) return;
  const double secs = std::chrono::duration<double>(now - best->start).count();
  std::fputs(fmt::format("{} {} {} {} {:3.0f}% {} {}", counter(), best->kind, best_id,
                         progress_bar_text(best->fraction), 100 * best->fraction, best->what,
                         format_seconds(secs))
                 .c_str(),
             out_);
  std::fflush(out_);
  live_ = true;
}

void StatusPrinter::node_cached() {
  std::lock_guard<std::mutex> g(mutex_);
  ++not_run_;
}

void StatusPrinter::node_skipped() {
  std::lock_guard<std::mutex> g(mutex_);
  ++not_run_;
}

void StatusPrinter::node_started(const std::string& id, const std::string& kind) {
  std::lock_guard<std::mutex> g(mutex_);
  running_[id] = {kind, std::chrono::steady_clock::now(), -1, "", 0};
}

void StatusPrinter::node_progress(const std::string& id, double fraction, const std::string& what) {
  std::lock_guard<std::mutex> g(mutex_);
  auto it = running_.find(id);
  if (it == running_.end()) return;
  Running& r = it->second;
  if (quiet_) return;
  r.fraction = fraction;
  r.what = what;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw_live();
    return;
  }
  // Plain output: one line per quarter, for nodes that take a while.
  const int step = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 4);
  if (step > r.last_plain_step && step < 4 && now - r.start > std::chrono::seconds(1)) {
    r.last_plain_step = step;
    std::fputs(
        fmt::format("{} {} {} {:.0f}% {}\n", counter(), r.kind, id, 100 * fraction, what).c_str(),
        out_);
    std::fflush(out_);
  }
}

void StatusPrinter::node_finished(const std::string& id, const std::string& kind, double seconds) {
  std::lock_guard<std::mutex> g(mutex_);
  running_.erase(id);
  ++finished_;
  if (quiet_) return;
  clear_live();
  std::fputs(fmt::format("{} {} {} {}\n", counter(), kind, id, format_seconds(seconds)).c_str(),
             out_);
  draw_live();
  std::fflush(out_);
}

void StatusPrinter::node_failed(const std::string& id, const std::string& kind,
                                const std::string& location, const std::string& cause,
                                double seconds) {
  std::lock_guard<std::mutex> g(mutex_);
  running_.erase(id);
  ++finished_;
  clear_live();
  std::string block = fmt::format("{} {} {} {}\nFAILED: {} {}", counter(), kind, id,
                                  format_seconds(seconds), kind, id);
  if (!location.empty()) block += " (" + location + ")";
  block += "\n" + cause + "\n";
  std::fputs(block.c_str(), out_);
  draw_live();
  std::fflush(out_);
}

void StatusPrinter::line(const std::string& text) {
  std::lock_guard<std::mutex> g(mutex_);
  clear_live();
  std::fputs((text + "\n").c_str(), out_);
  draw_live();
  std::fflush(out_);
}

}  // namespace relight::core
