#pragma once
/// The one owner of the terminal during a run (ninja's StatusPrinter): status lines
/// "[3/17] hdr_merge hdr/cond3 0.8s", FAILED blocks, a progress bar for long nodes when the
/// stream is a terminal (plain progress lines otherwise), and free-form messages. Thread-safe:
/// workers call it concurrently.
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>

namespace relight::core {

/// Draws a run's progress on one stream.
class StatusPrinter {
 public:
  /// `out` is not owned. `tty` enables the redrawn progress line. `total` = nodes in the run.
  /// `quiet` (`run --quiet`, for scripts) drops progress and the per-node status lines; FAILED
  /// blocks and line() messages (the summary, warnings) are still printed.
  StatusPrinter(std::FILE* out, bool tty, int total, bool quiet = false);

  /// A node was found up to date (lowers the count of nodes left to run).
  void node_cached();
  /// A node will not run because an input failed (lowers the count of nodes left to run).
  void node_skipped();
  /// A node's stage started.
  void node_started(const std::string& id, const std::string& kind);
  /// Progress of a running node, fraction in [0, 1]; rate-limited, drawn only for nodes that
  /// have run at least half a second.
  void node_progress(const std::string& id, double fraction, const std::string& what);
  /// A node's stage finished and its outputs are committed: prints "[i/n] kind id 0.8s".
  void node_finished(const std::string& id, const std::string& kind, double seconds);
  /// A node failed: prints the status line and the block
  /// "FAILED: kind id (LOCATION)\n<cause>".
  void node_failed(const std::string& id, const std::string& kind, const std::string& location,
                   const std::string& cause, double seconds);
  /// Prints one line (clearing the progress line first on a terminal).
  void line(const std::string& text);

 private:
  struct Running {
    std::string kind;
    std::chrono::steady_clock::time_point start;
    double fraction = -1;
    std::string what;
    int last_plain_step = 0;
  };
  void clear_live();
  void draw_live();
  std::string counter() const;

  std::FILE* out_;
  bool tty_;
  int total_;
  bool quiet_ = false;
  int finished_ = 0;
  int not_run_ = 0;  // cached or skipped
  bool live_ = false;
  std::chrono::steady_clock::time_point last_draw_{};
  std::map<std::string, Running> running_;
  std::mutex mutex_;
};

}  // namespace relight::core
