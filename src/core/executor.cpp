#include "core/executor.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

#include "base/error.h"
#include "base/files.h"
#include "base/strings.h"
#include "core/cache.h"
#include "core/hash.h"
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

/// The inputs of one node as the cache sees them.
struct ResolvedInputs {
  /// Per slot: (slot name, [(ref description, content token)]).
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> refs;
  std::map<std::string, std::vector<fs::path>> paths;
};

struct Decision {
  Reason reason = Reason::new_node;
  std::string detail;
  std::optional<NodeRecord> record;  // set when up to date
};

std::string compute_key(const Node& n, const ResolvedInputs& in) {
  Hasher h;
  h.add_field("relight-node-key-v1");
  h.add_field(n.kind);
  h.add_u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(n.version)));
  h.add_field(n.params.dump());
  h.add_u64(n.outputs.size());
  for (const auto& o : n.outputs) h.add_field(o);
  h.add_u64(in.refs.size());
  for (const auto& [slot, refs] : in.refs) {
    h.add_field(slot);
    h.add_u64(refs.size());
    for (const auto& r : refs) h.add_field(r.second);
  }
  return h.hex();
}

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  if (j.is_object() && !j.empty()) {
    for (const auto& [k, v] : j.items()) flatten(v, prefix.empty() ? k : prefix + "." + k, out);
    return;
  }
  out[prefix.empty() ? "(params)" : prefix] = j.dump();
}

std::string params_diff(const nlohmann::json& before, const nlohmann::json& after) {
  std::map<std::string, std::string> a, b;
  flatten(before, "", a);
  flatten(after, "", b);
  std::vector<std::string> parts;
  for (const auto& [k, v] : b) {
    auto it = a.find(k);
    if (it == a.end())
      parts.push_back(fmt::format("{} added: {}", k, v));
    else if (it->second != v)
      parts.push_back(fmt::format("{}: {} -> {}", k, it->second, v));
  }
  for (const auto& [k, v] : a)
    if (b.count(k) == 0) parts.push_back(fmt::format("{} removed (was {})", k, v));
  if (parts.size() > 3) {
    const std::size_t more = parts.size() - 3;
    parts.resize(3);
    parts.push_back(fmt::format("and {} more", more));
  }
  return join(parts, ", ");
}

std::string inputs_diff(const IdRecord& before, const ResolvedInputs& now) {
  std::vector<std::string> slots_before, slots_now;
  for (const auto& s : before.inputs) slots_before.push_back(s.first);
  for (const auto& s : now.refs) slots_now.push_back(s.first);
  if (slots_before != slots_now)
    return fmt::format("input slots ({}) -> ({})", join(slots_before, ", "), join(slots_now, ", "));
  for (std::size_t i = 0; i < now.refs.size(); ++i) {
    const auto& was = before.inputs[i].second;
    const auto& is = now.refs[i].second;
    if (was.size() != is.size())
      return fmt::format("slot '{}': {} -> {} inputs", now.refs[i].first, was.size(), is.size());
    for (std::size_t k = 0; k < is.size(); ++k)
      if (was[k].second != is[k].second) {
        std::string what = is[k].first;
        if (was[k].first != is[k].first) what = was[k].first + " -> " + is[k].first;
        return fmt::format("slot '{}': {}", now.refs[i].first, what);
      }
  }
  return "";
}

Decision decide(const Node& n, const std::string& key, const ResolvedInputs& in, Cache& cache,
                const std::set<std::string>& force) {
  Decision d;
  const bool forced = force.count(n.kind) != 0 || force.count(n.id) != 0;
  std::optional<NodeRecord> rec = cache.read_record(key);
  if (rec) {
    std::string missing;
    for (const auto& o : n.outputs) {
      auto it = rec->outputs.find(o);
      if (it == rec->outputs.end() || !cache.has_object(it->second)) {
        missing = o;
        break;
      }
    }
    if (forced) {
      d.reason = Reason::forced;
      d.detail = "--force " + (force.count(n.id) != 0 ? n.id : n.kind);
    } else if (missing.empty()) {
      d.reason = Reason::up_to_date;
      d.record = std::move(rec);
    } else {
      d.reason = Reason::output_missing;
      auto it = rec->outputs.find(missing);
      d.detail = fmt::format("output '{}'", missing);
      if (it != rec->outputs.end()) d.detail += " (object " + it->second + ")";
    }
    return d;
  }
  if (forced) {
    d.reason = Reason::forced;
    d.detail = "--force " + (force.count(n.id) != 0 ? n.id : n.kind);
    return d;
  }
  std::optional<IdRecord> idr = cache.read_id_record(n.id);
  if (!idr) {
    d.reason = Reason::new_node;
  } else if (idr->kind != n.kind) {
    d.reason = Reason::other_changed;
    d.detail = fmt::format("stage kind {} -> {}", idr->kind, n.kind);
  } else if (idr->version != n.version) {
    d.reason = Reason::version_changed;
    d.detail = fmt::format("{} version {} -> {}", n.kind, idr->version, n.version);
  } else if (idr->params != n.params) {
    d.reason = Reason::params_changed;
    d.detail = params_diff(idr->params, n.params);
  } else if (std::string diff = inputs_diff(*idr, in); !diff.empty()) {
    d.reason = Reason::input_changed;
    d.detail = diff;
  } else if (idr->outputs != n.outputs) {
    d.reason = Reason::other_changed;
    d.detail = fmt::format("declared outputs ({}) -> ({})", join(idr->outputs, ", "),
                           join(n.outputs, ", "));
  } else {
    d.reason = Reason::output_missing;
    d.detail = "the cache record of its last run is gone";
  }
  return d;
}

IdRecord make_id_record(const Node& n, const std::string& key, const ResolvedInputs& in) {
  IdRecord r;
  r.id = n.id;
  r.key = key;
  r.kind = n.kind;
  r.version = n.version;
  r.params = n.params;
  r.outputs = n.outputs;
  r.inputs = in.refs;
  return r;
}

bool is_dir_output(const std::string& name) { return !name.empty() && name.back() == '/'; }

std::string strip_slash(const std::string& name) {
  return is_dir_output(name) ? name.substr(0, name.size() - 1) : name;
}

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
          refs.emplace_back(o.node + ":" + o.output, "obj:" + object);
          paths.push_back(cache_.object_path(object));
        }
      }
      in.refs.emplace_back(slot.name, std::move(refs));
      in.paths[slot.name] = std::move(paths);
    }
    return in;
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
      std::optional<IdRecord> idr = cache_.read_id_record(n.id);
      const bool forced = options_.force.count(n.kind) != 0 || options_.force.count(n.id) != 0;
      r.state = NodeState::would_run;
      if (forced) {
        r.reason = Reason::forced;
        r.detail = "--force " + (options_.force.count(n.id) != 0 ? n.id : n.kind);
      } else if (!idr) {
        r.reason = Reason::new_node;
      } else if (idr->version != n.version) {
        r.reason = Reason::version_changed;
        r.detail = fmt::format("{} version {} -> {}", n.kind, idr->version, n.version);
      } else if (idr->params != n.params) {
        r.reason = Reason::params_changed;
        r.detail = params_diff(idr->params, n.params);
      } else {
        r.state = NodeState::maybe_run;
        r.reason = Reason::input_changed;
        r.detail = fmt::format("node '{}' upstream would run; reruns only if its output changes",
                               stale_dep);
      }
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
    r.key = compute_key(n, in);
    Decision d = decide(n, r.key, in, cache_, options_.force);
    r.reason = d.reason;
    r.detail = d.detail;
    if (d.reason == Reason::up_to_date) {
      r.state = NodeState::cached;
      r.outputs = d.record->outputs;
      r.seconds = d.record->seconds;
    } else {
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
    r.key = compute_key(n, in);
    Decision d = decide(n, r.key, in, cache_, options_.force);
    r.reason = d.reason;
    r.detail = d.detail;
    if (d.reason == Reason::up_to_date) {
      r.state = NodeState::cached;
      r.outputs = d.record->outputs;
      r.seconds = d.record->seconds;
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

/// Copies `from` (an object file) to `to` atomically unless `to` already holds the same bytes.
void publish_file(Cache& cache, const fs::path& from, const fs::path& to, bool durable) {
  std::error_code ec;
  if (fs::is_regular_file(to, ec) && fs::file_size(to, ec) == fs::file_size(from, ec) &&
      hash_file(to) == hash_file(from))
    return;
  fs::create_directories(to.parent_path(), ec);
  if (ec) fail("{}: cannot create output folder: {}", to.parent_path().string(), ec.message());
  const fs::path tmp = temporary_path_beside(to);
  fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
  if (ec) fail("{}: cannot write output: {}", to.string(), ec.message());
  fs::permissions(tmp,
                  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                      fs::perms::others_read,
                  ec);
  if (durable) sync_path(tmp);
  cache.fault("publish.before_rename");
  fs::rename(tmp, to, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    fail("{}: cannot move output into place: {}", to.string(), ec.message());
  }
  cache.fault("publish.after_rename");
}

/// Destinations written by publishing, per folder, to find debris of interrupted publishing.
using Published = std::map<fs::path, std::set<std::string>>;

/// True when `a` and `b` are regular files with the same bytes (the same file counts).
bool same_bytes(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(a, ec)) ||
      !fs::is_regular_file(fs::symlink_status(b, ec)))
    return false;
  if (fs::file_size(a, ec) != fs::file_size(b, ec)) return false;
  if (fs::equivalent(a, b, ec)) return true;
  return hash_file(a) == hash_file(b);
}

/// Files (and symlinks) under folder `dir`, as relative paths; empty when `dir` is not a folder.
std::set<fs::path> files_under(const fs::path& dir) {
  std::set<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir, ec))) return files;
  for (auto e = fs::recursive_directory_iterator(dir, ec); !ec && e != fs::end(e); e.increment(ec))
    if (!fs::is_directory(e->symlink_status(ec))) files.insert(e->path().lexically_relative(dir));
  return files;
}

/// How outputs are placed outside the cache: published copies (the user's files), or
/// materialised symlinks to the cache objects (for workflow engines: each link has its own
/// mtime, which Snakemake sets after a job, where hard links would share one with the object
/// and every other link to it).
enum class Placement { copy, symlink };

/// Creates `to` (which must not exist) from object file `from`.
void place(const fs::path& from, const fs::path& to, Placement how) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  if (ec) fail("{}: cannot create folder: {}", to.parent_path().string(), ec.message());
  if (how == Placement::symlink) {
    fs::create_symlink(from.lexically_relative(to.parent_path()), to, ec);
    if (ec) fail("{}: cannot create a link: {}", to.string(), ec.message());
    return;
  }
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) fail("{}: cannot write: {}", to.string(), ec.message());
  fs::permissions(to,
                  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                      fs::perms::others_read,
                  ec);
}

/// True when `to` already is what place(from, to, how) would make.
bool is_placed(const fs::path& from, const fs::path& to, Placement how) {
  if (how == Placement::copy) return same_bytes(from, to);
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(to, ec))) return false;
  return fs::read_symlink(to, ec) == from.lexically_relative(to.parent_path()) && !ec;
}

/// Puts the folder `staged` (beside `dest`) in place of `dest`, which may be missing, and
/// removes the old content: one atomic exchange where the file system supports it
/// (renameat2 RENAME_EXCHANGE), else the old folder is renamed aside first. An interruption
/// leaves `dest` old or new (or, without exchange, briefly absent) and temporary folders
/// beside it, which the next run removes.
void swap_in_folder(Cache& cache, const fs::path& staged, const fs::path& dest) {
  std::error_code ec;
  cache.fault("publish.before_rename");
  if (fs::exists(fs::symlink_status(dest, ec))) {
    if (::renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, dest.c_str(), RENAME_EXCHANGE) != 0) {
      const fs::path old = temporary_path_beside(dest);
      fs::rename(dest, old, ec);
      if (ec) fail("{}: cannot replace the folder: {}", dest.string(), ec.message());
      fs::rename(staged, dest, ec);
      if (ec) {
        std::error_code ec2;
        fs::rename(old, dest, ec2);
        fail("{}: cannot replace the folder: {}", dest.string(), ec.message());
      }
      cache.fault("publish.after_rename");
      fs::remove_all(old, ec);
      return;
    }
    cache.fault("publish.after_rename");
    fs::remove_all(staged, ec);  // now the old content
    return;
  }
  fs::create_directories(dest.parent_path(), ec);
  fs::rename(staged, dest, ec);
  if (ec) fail("{}: cannot move the folder into place: {}", dest.string(), ec.message());
  cache.fault("publish.after_rename");
}

/// Makes folder `dest` hold exactly the files of folder `object` (placed `how`), plus the
/// files of `dest` that `keep` accepts (outputs of other publications inside it, or Snakemake's
/// flag file). Nothing is written when `dest` already does. Otherwise a complete new folder is
/// built beside it (unchanged copies as hard links to the old ones, so they keep their mtime)
/// and swapped in.
template <typename Keep>
void replace_folder(Cache& cache, const fs::path& object, const fs::path& dest, Placement how,
                    bool durable, const Keep& keep) {
  const std::set<fs::path> want = files_under(object);
  const std::set<fs::path> have = files_under(dest);
  std::set<fs::path> unchanged;
  bool same = true;
  for (const auto& rel : want) {
    if (have.count(rel) != 0 && is_placed(object / rel, dest / rel, how))
      unchanged.insert(rel);
    else
      same = false;
  }
  for (const auto& rel : have)
    if (want.count(rel) == 0 && !keep(rel)) same = false;
  std::error_code ec;
  if (same && fs::is_directory(fs::symlink_status(dest, ec))) return;
  const fs::path staged = temporary_path_beside(dest);
  fs::create_directories(staged, ec);
  if (ec) fail("{}: cannot create folder: {}", staged.string(), ec.message());
  auto keep_old = [&](const fs::path& rel) {
    fs::create_directories((staged / rel).parent_path(), ec);
    fs::create_hard_link(dest / rel, staged / rel, ec);
    if (ec) fs::copy(dest / rel, staged / rel, fs::copy_options::copy_symlinks, ec);
    if (ec) fail("{}: cannot keep the file: {}", (dest / rel).string(), ec.message());
  };
  for (const auto& rel : want) {
    if (unchanged.count(rel) != 0 && how == Placement::copy)
      keep_old(rel);
    else
      place(object / rel, staged / rel, how);
  }
  for (const auto& rel : have)
    if (want.count(rel) == 0 && keep(rel)) keep_old(rel);
  if (durable) {
    for (const auto& rel : want) sync_path(staged / rel);
    sync_path(staged);
  }
  swap_in_folder(cache, staged, dest);
}

/// True when `path` is `prefix` or lies inside it (both relative, lexically).
bool is_within(const fs::path& path, const fs::path& prefix) {
  auto p = path.begin();
  for (auto q = prefix.begin(); q != prefix.end(); ++q, ++p)
    if (p == path.end() || *p != *q) return false;
  return true;
}

void publish(const Graph& graph, Cache& cache, const RunSummary& summary, const fs::path& out,
             bool durable, Published& published) {
  const auto& pubs = graph.publications();
  for (std::size_t k = 0; k < pubs.size(); ++k) {
    const Publication& p = pubs[k];
    const fs::path dest = out / p.to;
    published[dest.parent_path()].insert(dest.filename().string());
    const NodeResult* r = nullptr;
    for (const auto& n : summary.nodes)
      if (n.id == p.from.node) r = &n;
    if (r == nullptr || (r->state != NodeState::ran && r->state != NodeState::cached)) continue;
    auto it = r->outputs.find(p.from.output);
    if (it == r->outputs.end()) continue;
    const fs::path object = cache.object_path(it->second);
    if (!is_dir_output(p.from.output)) {
      publish_file(cache, object, dest, durable);
      continue;
    }
    // A folder is replaced as a whole (no frames left over from a longer rotation), keeping
    // what other publications put inside it.
    std::vector<fs::path> inside;
    for (std::size_t q = 0; q < pubs.size(); ++q) {
      const fs::path rel =
          pubs[q].to.lexically_normal().lexically_relative(p.to.lexically_normal());
      if (q != k && !rel.empty() && *rel.begin() != "..") inside.push_back(rel);
    }
    replace_folder(cache, object, dest, Placement::copy, durable, [&](const fs::path& rel) {
      for (const auto& prefix : inside)
        if (is_within(rel, prefix)) return true;
      return false;
    });
  }
}

/// Removes "NAME.tmp.*" files and folders that an interrupted run left beside published
/// outputs NAME.
void remove_publish_debris(const Published& published) {
  for (const auto& [dir, names] : published) {
    std::error_code ec;
    std::vector<fs::path> debris;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      const auto at = name.find(".tmp.");
      if (at != std::string::npos && names.count(name.substr(0, at)) != 0)
        debris.push_back(e.path());
    }
    for (const auto& d : debris) fs::remove_all(d, ec);
  }
}

/// Snakemake's flag file in directory outputs (written after a job; not an output of ours).
constexpr std::string_view kSnakemakeFlag = ".snakemake_timestamp";

/// Places node `n`'s outputs (result `r`) under `dir` (ExecutorOptions::materialise_dir).
void materialise(Cache& cache, const Node& n, const NodeResult& r, const fs::path& dir,
                 bool durable) {
  for (const auto& o : n.outputs) {
    // Absolute, so the relative link target is computed between two absolute folders.
    const fs::path object = fs::absolute(cache.object_path(r.outputs.at(o))).lexically_normal();
    const fs::path dest = materialised_path(fs::absolute(dir), n.id, o).lexically_normal();
    std::error_code ec;
    fs::create_directories(dest.parent_path(), ec);
    if (ec) fail("{}: cannot create folder: {}", dest.parent_path().string(), ec.message());
    if (is_dir_output(o)) {
      replace_folder(cache, object, dest, Placement::symlink, durable,
                     [](const fs::path& rel) { return rel == kSnakemakeFlag; });
    } else if (!is_placed(object, dest, Placement::symlink)) {
      const fs::path tmp = temporary_path_beside(dest);
      place(object, tmp, Placement::symlink);
      fs::rename(tmp, dest, ec);
      if (ec) {
        std::error_code ec2;
        fs::remove(tmp, ec2);
        fail("{}: cannot move the output into place: {}", dest.string(), ec.message());
      }
    }
    remove_publish_debris({{dest.parent_path(), {dest.filename().string()}}});
  }
}

/// Fails when dir/<id>/.params exists and differs from the node's declaration.
void check_declaration(const Node& n, const fs::path& dir) {
  const fs::path path = materialised_path(dir, n.id, ".params");
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  if (read_file_text(path) != node_declaration(n))
    fail(
        "{}: node '{}' is planned differently from when this workflow was exported (its "
        "params, stage version or inputs changed); export the workflow again",
        path.string(), n.id);
}

bool stream_is_tty(std::FILE* f, const std::optional<bool>& hint) {
  if (hint) return *hint;
  return ::isatty(::fileno(f)) == 1;
}

}  // namespace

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
  Session session(graph_, &runner_, options_, cache);
  const int total = options_.only_node ? 1 : static_cast<int>(graph_.nodes().size());
  StatusPrinter printer(out, stream_is_tty(out, options_.status_is_tty), total);
  RunSummary s = session.run(printer);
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
    Published published;
    publish(graph_, cache, s, options_.out_dir, options_.durable, published);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json doc = s.to_json();
    for (const auto& [k, v] : options_.run_info.items()) doc[k] = v;
    cache.write_atomic(options_.out_dir / "run.json", doc.dump(2) + "\n", "runjson");
    published[options_.out_dir].insert("run.json");
    remove_publish_debris(published);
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
  Session session(graph_, nullptr, options_, cache);
  return session.plan();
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
