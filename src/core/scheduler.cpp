// The scheduler (scheduler.h): dependency order, worker threads, commit of node outputs.
#include "core/scheduler.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "base/error.h"
#include "base/strings.h"
#include "core/explain.h"
#include "core/publish.h"

namespace relight::core {

namespace fs = std::filesystem;

namespace {

enum class Mode { run, lookup, ignore };

/// One run (or plan) of a graph.
class Session {
 public:
  Session(const Graph& graph, NodeRunner* runner, const ExecutorOptions& options, Cache& cache)
      : graph_(graph), runner_(runner), options_(options), cache_(cache) {
    order_ = graph.topological_order();
    const std::size_t n = graph.nodes().size();
    position_.resize(n);
    for (std::size_t p = 0; p < n; ++p) position_[order_[p]] = p;
    results_.resize(n);
    deps_.resize(n);
    users_.resize(n);
    modes_.assign(n, Mode::run);
    for (std::size_t i = 0; i < n; ++i) {
      deps_[i] = graph.dependencies(i);
      for (std::size_t d : deps_[i]) users_[d].push_back(i);
      const Node& node = graph.nodes()[i];
      results_[i].id = node.id;
      results_[i].kind = node.kind;
      results_[i].location = node.location;
    }
    if (options.only_node) select_only(*options.only_node);
  }

  RunSummary plan() {
    RunSummary s;
    for (std::size_t i : order_) {
      NodeResult& r = results_[i];
      if (modes_[i] == Mode::ignore) {
        r.state = NodeState::not_needed;
        continue;
      }
      plan_node(i);
    }
    finish_summary(s);
    for (std::size_t i : order_) {
      if (modes_[i] != Mode::run) continue;
      const NodeResult& r = results_[i];
      if (r.state == NodeState::would_run || r.state == NodeState::maybe_run) ++s.would_run;
      if (r.state == NodeState::cached) ++s.cached;
    }
    return s;
  }

  RunSummary run(StatusPrinter& printer) {
    printer_ = &printer;
    for (std::size_t i = 0; i < results_.size(); ++i)
      if (modes_[i] == Mode::ignore) {
        results_[i].state = NodeState::not_needed;
      } else {
        ++remaining_;
      }
    pending_.assign(results_.size(), 0);
    for (std::size_t i = 0; i < results_.size(); ++i) {
      if (modes_[i] == Mode::ignore) continue;
      for (std::size_t d : deps_[i])
        if (modes_[d] != Mode::ignore) ++pending_[i];
      if (pending_[i] == 0) ready_.insert(position_[i]);
    }
    const int jobs = options_.only_node ? 1 : std::max(1, options_.jobs);
    std::vector<std::thread> workers;
    for (int j = 1; j < jobs; ++j) workers.emplace_back([this] { work(); });
    work();
    for (auto& t : workers) t.join();
    if (fatal_) std::rethrow_exception(fatal_);
    RunSummary s;
    finish_summary(s);
    for (const auto& r : s.nodes) {
      if (r.state == NodeState::ran || r.state == NodeState::failed) ++s.ran;
      if (r.state == NodeState::cached) ++s.cached;
      if (r.state == NodeState::failed) ++s.failed;
      if (r.state == NodeState::skipped) ++s.skipped;
    }
    // Lookups (upstream of --node) are not part of the count.
    for (std::size_t i = 0; i < results_.size(); ++i)
      if (modes_[i] == Mode::lookup) --s.cached;
    return s;
  }

  const NodeResult& result(std::size_t i) const { return results_[i]; }

 private:
  void select_only(const std::string& id) {
    const Node* target = graph_.find(id);
    if (target == nullptr) {
      std::vector<std::string> ids;
      for (const auto& n : graph_.nodes()) ids.push_back(n.id);
      fail("--node: no node '{}' in the graph{}", id, did_you_mean(id, ids));
    }
    const std::size_t t = graph_.index_of(id);
    modes_.assign(modes_.size(), Mode::ignore);
    std::vector<std::size_t> stack = deps_[t];
    while (!stack.empty()) {
      std::size_t i = stack.back();
      stack.pop_back();
      if (modes_[i] == Mode::lookup) continue;
      modes_[i] = Mode::lookup;
      for (std::size_t d : deps_[i]) stack.push_back(d);
    }
    modes_[t] = Mode::run;
  }

  void finish_summary(RunSummary& s) {
    for (std::size_t i : order_) {
      if (modes_[i] == Mode::run) ++s.total;
      if (modes_[i] != Mode::ignore || !options_.only_node) s.nodes.push_back(results_[i]);
    }
    s.sources_hashed = cache_.sources_hashed();
  }

  /// Hashes (and locates) every input of node i. Throws UserError for a missing source file.
  ResolvedInputs resolve(std::size_t i, bool update_stat_cache) {
    const Node& n = graph_.nodes()[i];
    ResolvedInputs in;
    for (const auto& slot : n.inputs) {
      std::vector<std::pair<std::string, std::string>> refs;
      std::vector<fs::path> paths;
      for (const auto& ref : slot.refs) {
        if (const auto* src = std::get_if<SourceRef>(&ref)) {
          const fs::path abs = fs::absolute(src->path).lexically_normal();
          refs.emplace_back(src->path.string(),
                            "file:" + cache_.source_hash(abs, update_stat_cache));
          paths.push_back(abs);
        } else {
          const auto& o = std::get<NodeOutputRef>(ref);
          const NodeResult& up = results_[graph_.index_of(o.node)];
          const std::string& object = up.outputs.at(o.output);
          // In a run every input object is checked before a stage reads it (memoised: an
          // object made or checked earlier in this run is not hashed again).
          if (update_stat_cache && !cache_.verify_object(object))
            fail("input '{}' (output '{}' of node '{}') was damaged in the cache during this run; "
                 "run again to recompute it",
                 slot.name, o.output, o.node);
          refs.emplace_back(o.node + ":" + o.output, "obj:" + object);
          paths.push_back(cache_.object_path(object));
        }
      }
      in.refs.emplace_back(slot.name, std::move(refs));
      in.paths[slot.name] = std::move(paths);
    }
    return in;
  }

  /// Says that node `n`'s cached output `output` was damaged and evicted (so it runs again).
  void warn_damaged(const Node& n, const std::string& output) {
    printer_->line(fmt::format(
        "warning: node '{}' ({}{}): its cached output '{}' was damaged (its bytes no longer "
        "match their hash); evicted it, the node runs again",
        n.id, n.kind, n.location.empty() ? "" : ", " + n.location, output));
  }

  /// Computes node i's key and decision: sets its result's key, reason and detail, and when it
  /// is up to date its state (cached), outputs and recorded time. `verify`: see decide().
  Decision decide_node(std::size_t i, const ResolvedInputs& in, bool verify) {
    const Node& n = graph_.nodes()[i];
    NodeResult& r = results_[i];
    r.key = compute_key(n, in);
    Decision d = decide(n, r.key, in, cache_, options_.force, verify);
    r.reason = d.reason;
    r.detail = d.detail;
    if (!d.damaged.empty()) warn_damaged(n, d.damaged);
    if (d.reason == Reason::up_to_date) {
      r.state = NodeState::cached;
      r.outputs = d.record->outputs;
      r.seconds = d.record->seconds;
    }
    return d;
  }

  void plan_node(std::size_t i) {
    const Node& n = graph_.nodes()[i];
    NodeResult& r = results_[i];
    std::string stale_dep;
    for (std::size_t d : deps_[i])
      if (results_[d].state == NodeState::would_run || results_[d].state == NodeState::maybe_run) {
        stale_dep = graph_.nodes()[d].id;
        break;
      }
    if (!stale_dep.empty()) {
      StaleUpstream s = explain_stale_upstream(n, stale_dep, cache_, options_.force);
      r.state = s.state;
      r.reason = s.reason;
      r.detail = std::move(s.detail);
      return;
    }
    ResolvedInputs in;
    try {
      in = resolve(i, false);
    } catch (const UserError& e) {
      r.state = NodeState::would_run;
      r.reason = Reason::input_changed;
      r.detail = e.what();
      return;
    }
    const Decision d = decide_node(i, in, printer_ != nullptr);
    if (d.reason != Reason::up_to_date) {
      r.state = NodeState::would_run;
      if (modes_[i] == Mode::lookup)
        fail(
            "--node {}: it reads node '{}', which is not in the cache ({}{}); run that node "
            "first",
            *options_.only_node, n.id, reason_name(d.reason),
            d.detail.empty() ? "" : ": " + d.detail);
    }
  }

  void work() {
    std::unique_lock<std::mutex> lk(mutex_);
    for (;;) {
      cv_.wait(lk, [&] { return !ready_.empty() || remaining_ == 0 || fatal_; });
      if (ready_.empty() || fatal_) return;
      const std::size_t i = order_[*ready_.begin()];
      ready_.erase(ready_.begin());
      lk.unlock();
      try {
        process(i);
      } catch (...) {
        lk.lock();
        if (!fatal_) fatal_ = std::current_exception();
        cv_.notify_all();
        return;
      }
      lk.lock();
      complete(i);
      cv_.notify_all();
    }
  }

  /// Called with mutex_ held once node i has a final state.
  void complete(std::size_t i) {
    --remaining_;
    for (std::size_t u : users_[i]) {
      if (modes_[u] == Mode::ignore) continue;
      if (--pending_[u] != 0) continue;
      std::string bad;
      for (std::size_t d : deps_[u])
        if (results_[d].state == NodeState::failed || results_[d].state == NodeState::skipped) {
          bad = results_[d].id;
          break;
        }
      if (bad.empty()) {
        ready_.insert(position_[u]);
        continue;
      }
      NodeResult& r = results_[u];
      r.state = NodeState::skipped;
      r.error = fmt::format(
          "an input comes from node '{}', which {}", bad,
          results_[graph_.index_of(bad)].state == NodeState::failed ? "failed" : "was skipped");
      printer_->node_skipped();
      complete(u);
    }
  }

  void process(std::size_t i) {
    const Node& n = graph_.nodes()[i];
    NodeResult& r = results_[i];
    if (modes_[i] == Mode::lookup) {
      plan_node(i);  // throws when the node is not in the cache
      return;
    }
    ResolvedInputs in;
    try {
      in = resolve(i, true);
    } catch (const UserError& e) {
      r.state = NodeState::failed;
      r.error = e.what();
      printer_->node_failed(n.id, n.kind, n.location, r.error, 0);
      return;
    }
    if (decide_node(i, in, true).reason == Reason::up_to_date) {
      std::optional<IdRecord> idr = cache_.read_id_record(n.id);
      if (!idr || idr->key != r.key) cache_.write_id_record(make_id_record(n, r.key, in));
      printer_->node_cached();
      return;
    }
    execute(i, in);
  }

  void execute(std::size_t i, const ResolvedInputs& in) {
    const Node& n = graph_.nodes()[i];
    NodeResult& r = results_[i];
    cache_.fault("node.start");
    const fs::path tmp = cache_.make_temp_dir(r.key);
    NodeJob job;
    job.inputs = in.paths;
    job.output_dir = tmp;
    StatusPrinter* printer = printer_;
    const std::string id = n.id;
    job.progress = [printer, id](double f, const std::string& what) {
      printer->node_progress(id, f, what);
    };
    printer_->node_started(n.id, n.kind);
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    try {
      runner_->run(n, job);
      r.seconds = elapsed();
      cache_.fault("node.stage_done");
      NodeRecord rec;
      rec.key = r.key;
      rec.id = n.id;
      rec.kind = n.kind;
      rec.version = n.version;
      for (const auto& [slot, refs] : in.refs) {
        std::vector<std::string> hashes;
        for (const auto& ref : refs) hashes.push_back(ref.second);
        rec.inputs.emplace_back(slot, std::move(hashes));
      }
      rec.seconds = r.seconds;
      for (const auto& o : n.outputs) {
        const fs::path produced = tmp / strip_slash(o);
        std::error_code ec;
        const bool dir = is_dir_output(o);
        if (!fs::exists(fs::symlink_status(produced, ec)))
          fail("the stage did not write its declared output '{}'", o);
        if (dir != fs::is_directory(fs::symlink_status(produced, ec)))
          fail("the stage wrote output '{}' as a {} where a {} was declared", o,
               dir ? "file" : "folder", dir ? "folder" : "file");
        if (!dir && !fs::is_regular_file(fs::symlink_status(produced, ec)))
          fail("the stage wrote output '{}' as something other than a regular file", o);
        rec.outputs[o] = cache_.commit_object(produced, o, dir);
      }
      cache_.sync_objects();
      cache_.write_record(rec);
      cache_.write_id_record(make_id_record(n, r.key, in));
      r.outputs = rec.outputs;
      r.state = NodeState::ran;
    } catch (const std::exception& e) {
      r.state = NodeState::failed;
      r.error = e.what();
    } catch (...) {
      r.state = NodeState::failed;
      r.error = "the stage threw an unknown exception";
    }
    std::error_code ec;
    fs::remove_all(tmp, ec);
    if (r.state == NodeState::ran) {
      printer_->node_finished(n.id, n.kind, r.seconds);
    } else {
      if (r.seconds == 0) r.seconds = elapsed();
      printer_->node_failed(n.id, n.kind, n.location, r.error, r.seconds);
    }
  }

  const Graph& graph_;
  NodeRunner* runner_;
  const ExecutorOptions& options_;
  Cache& cache_;
  StatusPrinter* printer_ = nullptr;
  std::vector<std::size_t> order_, position_;
  std::vector<NodeResult> results_;
  std::vector<std::vector<std::size_t>> deps_, users_;
  std::vector<Mode> modes_;
  std::vector<int> pending_;
  std::set<std::size_t> ready_;  // topological positions
  std::size_t remaining_ = 0;
  std::exception_ptr fatal_;
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace

RunSummary run_graph(const Graph& graph, NodeRunner& runner, const ExecutorOptions& options,
                     Cache& cache, StatusPrinter& printer) {
  Session session(graph, &runner, options, cache);
  return session.run(printer);
}

RunSummary plan_graph(const Graph& graph, const ExecutorOptions& options, Cache& cache) {
  Session session(graph, nullptr, options, cache);
  return session.plan();
}

}  // namespace relight::core
