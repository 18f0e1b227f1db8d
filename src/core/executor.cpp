#include "core/executor.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "base/error.h"
#include "base/files.h"
#include "base/strings.h"
#include "core/cache.h"
#include "core/hash.h"
#include "core/publish.h"
#include "core/scheduler.h"
#include "core/status_printer.h"

namespace relight::core {

namespace fs = std::filesystem;

std::string_view reason_name(Reason reason) {
  switch (reason) {
    case Reason::up_to_date:
      return "up to date";
    case Reason::new_node:
      return "new";
    case Reason::params_changed:
      return "params changed";
    case Reason::input_changed:
      return "input changed";
    case Reason::version_changed:
      return "stage version changed";
    case Reason::output_missing:
      return "output missing";
    case Reason::output_damaged:
      return "output damaged";
    case Reason::forced:
      return "forced";
    case Reason::other_changed:
      return "declaration changed";
  }
  return "?";
}

std::string_view state_name(NodeState state) {
  switch (state) {
    case NodeState::cached:
      return "cached";
    case NodeState::ran:
      return "ran";
    case NodeState::failed:
      return "failed";
    case NodeState::skipped:
      return "skipped";
    case NodeState::would_run:
      return "would run";
    case NodeState::maybe_run:
      return "maybe";
    case NodeState::not_needed:
      return "-";
  }
  return "?";
}

std::string RunSummary::summary_line() const {
  return fmt::format("ran {} of {} nodes ({} cached) in {:.1f} s", ran, total, cached, seconds);
}

nlohmann::json RunSummary::to_json() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& n : nodes) {
    nlohmann::json j = {{"id", n.id},
                        {"kind", n.kind},
                        {"state", std::string(state_name(n.state))},
                        {"reason", std::string(reason_name(n.reason))},
                        {"seconds", n.seconds},
                        {"key", n.key},
                        {"outputs", n.outputs}};
    if (!n.location.empty()) j["location"] = n.location;
    if (!n.detail.empty()) j["detail"] = n.detail;
    if (!n.error.empty()) j["error"] = n.error;
    list.push_back(std::move(j));
  }
  return {{"total", total},     {"ran", ran},         {"cached", cached}, {"failed", failed},
          {"skipped", skipped}, {"seconds", seconds}, {"nodes", list}};
}

namespace {

/// Where a failed run's run.json goes (OUT/run.json stays the last good run's).
constexpr std::string_view kFailedRunJson = "run.failed.json";

bool stream_is_tty(std::FILE* f, const std::optional<bool>& hint) {
  if (hint) return *hint;
  return ::isatty(::fileno(f)) == 1;
}

}  // namespace

std::string Executor::run_json(const RunSummary& s) const {
  nlohmann::json doc = s.to_json();
  for (const auto& [k, v] : options_.run_info.items()) doc[k] = v;
  for (const auto& [k, rel] : options_.run_json_records) {
    std::error_code ec;
    const fs::path p = options_.out_dir / rel;
    if (options_.out_dir.empty() || !fs::is_regular_file(p, ec)) continue;
    try {
      doc[k] = nlohmann::json::parse(read_file_text(p));
    } catch (const std::exception&) {
      // not JSON: left out (the file itself is published as it is)
    }
  }
  return doc.dump(2) + "\n";
}

Executor::Executor(const Graph& graph, NodeRunner& runner, ExecutorOptions options)
    : graph_(graph), runner_(runner), options_(std::move(options)) {
  if (options_.jobs < 1) fail("--jobs must be at least 1, found {}", options_.jobs);
  graph_.validate();
}

RunSummary Executor::run() {
  const auto t0 = std::chrono::steady_clock::now();
  std::FILE* out = options_.status_stream != nullptr ? options_.status_stream : stdout;
  Cache cache(options_.cache_dir, options_.faults, options_.durable);
  cache.create();
  // One-node runs (a workflow engine's jobs) share the cache: each write is atomic under a
  // unique temporary name, and only a whole run (exclusive) may wipe debris.
  const bool node_run = options_.only_node.has_value();
  const bool materialising = node_run && !options_.materialise_dir.empty();
  if (materialising) {
    const Node* target = graph_.find(*options_.only_node);
    if (target != nullptr) check_declaration(*target, options_.materialise_dir);
  }
  cache.lock(options_.lock_timeout_seconds, out, node_run);
  if (!node_run) cache.wipe_debris();
  cache.load_stat_cache();
  const int total = options_.only_node ? 1 : static_cast<int>(graph_.nodes().size());
  StatusPrinter printer(out, stream_is_tty(out, options_.status_is_tty), total, options_.quiet);
  RunSummary s = run_graph(graph_, runner_, options_, cache, printer);
  cache.save_stat_cache(node_run);
  if (materialising) {
    const Node& target = graph_.nodes()[graph_.index_of(*options_.only_node)];
    for (const auto& r : s.nodes)
      if (r.id == target.id && (r.state == NodeState::ran || r.state == NodeState::cached))
        materialise(cache, target, r, options_.materialise_dir, options_.durable);
  }
  if (!options_.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options_.out_dir, ec);
    if (ec)
      fail("{}: cannot create the output folder: {}", options_.out_dir.string(), ec.message());
    // Runs on other caches may publish to the same folder: one at a time.
    const FolderLock out_lock(options_.out_dir);
    const fs::path failed_json = options_.out_dir / kFailedRunJson;
    if (s.ok()) {
      Published published;
      publish(graph_, cache, s, options_.out_dir, options_.durable, published);
      s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cache.write_atomic(options_.out_dir / "run.json", run_json(s), "runjson");
      fs::remove(failed_json, ec);
      published[options_.out_dir].insert("run.json");
      published[options_.out_dir].insert(std::string(kFailedRunJson));
      remove_publish_debris(published);
    } else {
      // A failed run replaces nothing: every output (run.json too) stays the last good run's.
      s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cache.write_atomic(failed_json, run_json(s), "runjson");
      printer.line(fmt::format(
          "outputs in {} left as they were (this run failed; its record is {})",
          options_.out_dir.string(), failed_json.string()));
    }
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (s.failed > 0 || s.skipped > 0) {
    std::vector<std::string> failed, skipped;
    for (const auto& r : s.nodes) {
      if (r.state == NodeState::failed) failed.push_back(r.id);
      if (r.state == NodeState::skipped) skipped.push_back(r.id);
    }
    std::string text = fmt::format("{} node{} failed: {}", failed.size(),
                                   failed.size() == 1 ? "" : "s", join(failed, ", "));
    if (!skipped.empty())
      text += fmt::format("; {} skipped because an input failed: {}", skipped.size(),
                          join(skipped, ", "));
    printer.line(text);
  } else if (s.ran == 0) {
    printer.line("no work to do.");
  }
  printer.line(s.summary_line());
  return s;
}

RunSummary Executor::plan() {
  Cache cache(options_.cache_dir, options_.faults);
  if (cache.exists()) cache.load_stat_cache();
  return plan_graph(graph_, options_, cache);
}

std::string node_declaration(const Node& node) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& slot : node.inputs) {
    nlohmann::json refs = nlohmann::json::array();
    for (const auto& ref : slot.refs) {
      if (const auto* src = std::get_if<SourceRef>(&ref))
        refs.push_back("file:" + fs::absolute(src->path).lexically_normal().string());
      else
        refs.push_back("node:" + describe(ref));
    }
    inputs.push_back({slot.name, refs});
  }
  nlohmann::json j = {{"id", node.id},         {"kind", node.kind},       {"version", node.version},
                      {"params", node.params}, {"outputs", node.outputs}, {"inputs", inputs}};
  j["declaration"] = hash_text(j.dump());
  return j.dump(1) + "\n";
}

fs::path materialised_path(const fs::path& dir, const std::string& id, const std::string& output) {
  fs::path p = dir;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = std::min(id.find('/', begin), id.size());
    const std::string part = id.substr(begin, end - begin);
    if (part.empty() || part == "." || part == "..")
      fail("node id '{}' cannot name a folder (empty, '.' or '..' part)", id);
    p /= part;
    if (end == id.size()) break;
    begin = end + 1;
  }
  return p / strip_slash(output);
}

void print_plan(const RunSummary& plan, std::FILE* out) {
  for (const auto& r : plan.nodes) {
    if (r.state != NodeState::would_run && r.state != NodeState::maybe_run) continue;
    std::string line =
        fmt::format("{} {} {}: {}", r.state == NodeState::would_run ? "would run" : "may run",
                    r.kind, r.id, reason_name(r.reason));
    if (!r.detail.empty()) line += " (" + r.detail + ")";
    if (!r.location.empty()) line += "  [" + r.location + "]";
    std::fprintf(out, "%s\n", line.c_str());
  }
  if (plan.would_run == 0)
    std::fprintf(out, "no work to do.\n");
  else
    std::fprintf(out, "would run %d of %d nodes (%d cached)\n", plan.would_run, plan.total,
                 plan.cached);
  std::fflush(out);
}

}  // namespace relight::core