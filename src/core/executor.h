#pragma once
/// The DAG executor: runs a Graph (graph.h) against a content-addressed cache, reruns only what
/// changed, and explains why each stale node runs (ninja's `-d explain`).
///
/// Cache layout under ExecutorOptions::cache_dir (every file is written to a temporary file,
/// flushed and renamed, so a run killed at any instant leaves nothing a later run trusts):
///     objects/<hash><ext>     artifacts by content (xxh3-128 hex, plus the output's extension;
///                             a directory output is a folder objects/<hash>/)
///     nodes/<key>.json        one record per node key: input hashes, output name -> object,
///                             timing. Written last, after every object is in place.
///     ids/<hash of id>.json   "the last key of node id X" with its kind, version, params and
///                             input hashes, to tell WHICH part of a stale node changed
///     stat-cache.json         path -> (size, mtime_ns, content hash) of source files
///     lock                    flock()ed by the run that owns the cache
///     tmp/                    output folders of running nodes (wiped when a run starts)
///
/// Node key = xxh3-128 over (kind, version, canonical params, declared outputs, and for each
/// input slot in order its name and the content hash of every ref). A node output's hash is
/// the hash of its bytes, so a rerun that reproduces identical bytes leaves the keys of its
/// dependents unchanged and they stay cached (early cut-off).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/graph.h"

namespace relight::core {

/// What a running node sees (the executor fills it; the runner must not keep it).
struct NodeJob {
  /// Input file paths per slot name, in the slot's order: source files as given (made
  /// absolute), node outputs as read-only paths inside the cache (a directory output is a
  /// folder). Never write to them.
  std::map<std::string, std::vector<std::filesystem::path>> inputs;
  /// An empty folder (inside the cache's tmp/); write each declared output as
  /// output_dir / name (a directory output: output_dir / "frames/" as a folder).
  std::filesystem::path output_dir;
  /// Reports progress of a long node: fraction in [0, 1] and a short label ("frame 12/360").
  /// Thread-safe; cheap to call often (the status printer rate-limits drawing).
  std::function<void(double fraction, const std::string& what)> progress;
};

/// Runs one node's stage. Implementations: the stage-registry bridge (src/cli/runner.h), toy
/// stages in tests. Called from worker threads (several at once when jobs > 1), so it must be
/// thread-safe. Failure = any exception; its what() becomes the cause in the FAILED block.
class NodeRunner {
 public:
  virtual ~NodeRunner() = default;
  /// Runs `node`, reading `job.inputs` and writing every declared output into job.output_dir.
  virtual void run(const Node& node, const NodeJob& job) = 0;
};

/// Test hook: called at named points of the commit path ("object.before_rename", ...). A test
/// build's injector may kill the process (SIGKILL) at the Nth call to prove crash safety. Only
/// consulted when compiled with RELIGHT_FAULT_INJECTION; never global: passed in the options.
class FaultInjector {
 public:
  virtual ~FaultInjector() = default;
  /// Called at fault point `point`; may not return (e.g. raise(SIGKILL)).
  virtual void at(std::string_view point) = 0;
};

/// Why a node would run (or did run).
enum class Reason {
  up_to_date,       ///< cached: record for its key exists and every output object is present
  new_node,         ///< no record for this node id and none for its key
  params_changed,   ///< same id ran before with other params
  input_changed,    ///< an input's content (source file or upstream output) changed
  version_changed,  ///< the stage kind's version changed
  output_missing,   ///< record for its key exists but an output object is gone
  output_damaged,   ///< an output object's bytes no longer hash to its name (it was evicted)
  forced,           ///< --force named its kind or id
  other_changed,    ///< key differs for another reason (e.g. declared outputs changed)
};

/// Short name of a reason: "new", "params changed", "input changed", "stage version changed",
/// "output missing", "output damaged", "forced", "up to date", "declaration changed".
std::string_view reason_name(Reason reason);

/// The outcome of one node in a run (or in a dry run / status).
enum class NodeState {
  cached,      ///< up to date, not run
  ran,         ///< ran and committed its outputs
  failed,      ///< its stage threw, or an output was missing; `error` says why
  skipped,     ///< not run because an input comes from a failed or skipped node
  would_run,   ///< dry run / status: would run (`reason`, `detail`)
  maybe_run,   ///< dry run / status: an upstream node would run; reruns only if its bytes change
  not_needed,  ///< `--node ID` run: outside the requested node
};

/// Short name of a state ("cached", "ran", "failed", "skipped", "would run", "maybe", "-").
std::string_view state_name(NodeState state);

/// One node's line in the run report.
struct NodeResult {
  std::string id;
  std::string kind;
  std::string location;  ///< the node's manifest location (may be empty)
  NodeState state = NodeState::cached;
  Reason reason = Reason::up_to_date;
  /// Which part changed, for messages: "weighting: \"hat\" -> \"tent\"", "slot 'brackets':
  /// c/0.png", "output 'radiance.exr' of node 'hdr/c3'"... Empty when nothing to add.
  std::string detail;
  std::string error;   ///< failed: the cause; skipped: which failed node it depended on
  std::string key;     ///< node key (hex), empty when not computable (dry run downstream)
  double seconds = 0;  ///< wall time of the stage (ran/failed), of the recorded run (cached)
  std::map<std::string, std::string> outputs;  ///< output name -> object name in the cache
};

/// Summary of Executor::run / Executor::plan.
struct RunSummary {
  std::vector<NodeResult> nodes;  ///< in the graph's topological order
  int total = 0;                  ///< nodes in the graph (M)
  int ran = 0;                    ///< nodes whose stage ran, successful or not (N)
  int cached = 0;                 ///< nodes found up to date (K)
  int failed = 0;
  int skipped = 0;
  int would_run = 0;       ///< plan only: nodes that would run (would_run + maybe_run)
  int sources_hashed = 0;  ///< source files read to hash them (the rest came from the stat cache)
  double seconds = 0;      ///< wall time of the whole run
  bool ok() const { return failed == 0 && skipped == 0; }
  /// "ran N of M nodes (K cached) in T s" (T with one decimal).
  std::string summary_line() const;
  /// The run.json document: every node's state, reason, detail, timing, key, outputs.
  nlohmann::json to_json() const;
};

/// How the executor runs. Defaults are what `relight-pipeline run` uses.
struct ExecutorOptions {
  std::filesystem::path cache_dir = ".relight-cache";
  int jobs = 1;  ///< worker threads (>= 1)
  /// Node kinds or node ids to rerun even when cached (`--force STAGE`).
  std::set<std::string> force;
  /// When set, run only this node id (`--node ID`): every input it reads from another node
  /// must already be in the cache (UserError otherwise, naming the missing upstream node).
  std::optional<std::string> only_node;
  /// When non-empty, publications are copied here after a successful run (atomically, each
  /// file via a temporary file and a rename), with DIR/run.json. A run with a failed or skipped
  /// node publishes nothing (every earlier output stays byte for byte, run.json included) and
  /// writes its record to DIR/run.failed.json instead (removed by the next successful run).
  std::filesystem::path out_dir;
  /// Extra fields merged into run.json (e.g. the planner's `auto` decisions with reasons).
  nlohmann::json run_info = nlohmann::json::object();
  /// run.json fields read from files the run published: key -> path under out_dir (JSON),
  /// read after publishing; a key whose file is absent or not JSON is left out.
  std::map<std::string, std::filesystem::path> run_json_records;
  /// How long to wait for another run holding the cache lock, in seconds; 0 fails at once.
  /// While waiting, one message is printed. On timeout: UserError naming the lock file.
  double lock_timeout_seconds = 300;
  /// Where the status printer writes (status lines, FAILED blocks, summary); nullptr = stdout.
  std::FILE* status_stream = nullptr;
  /// `run --quiet`: no progress and no per-node status lines (FAILED blocks and the summary
  /// stay).
  bool quiet = false;
  /// Whether status_stream is an interactive terminal (progress bars, redrawn line). When
  /// unset the executor asks isatty().
  std::optional<bool> status_is_tty;
  /// Flush every cache file to disk (fsync) before it is renamed into place, and the objects
  /// folder before a node record names them, so a power cut cannot leave a record whose
  /// objects are lost. Off only for scratch caches (unit tests): a killed process is still
  /// safe without it, a power cut may not be.
  bool durable = true;
  /// Fault-injection hook (test builds only; see FaultInjector). Not owned; may be null.
  FaultInjector* faults = nullptr;
  /// With only_node, for workflow engines that track files (Snakemake, `export`): once the
  /// node is in the cache (ran or cached), its outputs are also placed at
  /// materialise_dir/<node id>/<output name> (a directory output as a folder), as hard links
  /// to the cache objects (copies where links fail), each replaced atomically and left as it
  /// is when it already holds the object. When materialise_dir/<node id>/.params exists it
  /// must hold node_declaration(node), else UserError: the workflow was exported from another
  /// plan and must be exported again.
  std::filesystem::path materialise_dir;
};

/// Runs graphs against one cache. Not copyable; one Executor per run.
class Executor {
 public:
  /// `graph` and `runner` must outlive the executor. Throws UserError when graph.validate()
  /// fails or jobs < 1.
  Executor(const Graph& graph, NodeRunner& runner, ExecutorOptions options);

  /// Runs every stale node (or just options.only_node), keeps going after a failure (its
  /// dependents are skipped, independent branches finish), commits outputs to the cache,
  /// publishes, writes run.json, and prints status lines, FAILED blocks, "no work to do." when
  /// nothing was stale, and last the summary line. Takes the cache lock for the whole run
  /// (exclusive; shared for a --node run, which leaves debris of other runs alone).
  /// Returns the summary (check ok()); throws UserError for problems that stop the run
  /// before any node (lock timeout, unreadable source file is a node failure instead).
  RunSummary run();

  /// What run() would do, without running anything or writing to the cache (the stat cache
  /// is not updated): each node's state (cached / would_run / maybe_run) and reason with its
  /// detail. Used by --dry-run and `status`. Missing source files make the node would_run
  /// with detail "source file missing: PATH".
  RunSummary plan();

 private:
  /// The run.json document of `s` with options.run_info merged in, as text.
  std::string run_json(const RunSummary& s) const;
  const Graph& graph_;
  NodeRunner& runner_;
  ExecutorOptions options_;
};

/// A node's declaration as text (JSON with a trailing newline): its kind, version, params,
/// declared outputs and input refs (slot names, source paths made absolute, upstream
/// node:output), and their hash. A node's key changes only when its declaration or the content
/// of an input changes, so a file-tracking workflow engine that reruns a node when this text
/// changes (`export` writes it to <dir>/<node id>/.params, rewriting it only when it differs)
/// or when an input file changes reruns a superset of what the executor reruns: the difference
/// is the nodes the executor finds cached (early cut-off), which then return at once.
std::string node_declaration(const Node& node);

/// Path of node `id`'s materialised output `output` under `dir` ("frames/" -> dir/ID/frames).
/// Throws UserError when the id has an empty, "." or ".." component.
std::filesystem::path materialised_path(const std::filesystem::path& dir, const std::string& id,
                                        const std::string& output);

/// Prints a plan (Executor::plan) as `status` and `--dry-run` do: one line per stale node,
/// "would run hdr_merge hdr/c3: params changed (weighting: \"hat\" -> \"tent\")", then
/// "no work to do." or "would run N of M nodes (K cached)".
void print_plan(const RunSummary& plan, std::FILE* out);

/// What `clean` removed.
struct CleanReport {
  int objects_removed = 0;
  int records_removed = 0;  ///< node records whose objects are gone or that are unreadable
  std::uint64_t bytes_freed = 0;
};

/// Drops cache objects that no node record refers to, node records that are unreadable or
/// name missing objects, id records pointing to removed keys, and leftover tmp/ folders.
/// Takes the cache lock (waiting up to `lock_timeout_seconds`). A missing cache folder is an
/// empty cache. Throws UserError when the folder is not a relight cache.
CleanReport clean_cache(const std::filesystem::path& cache_dir, double lock_timeout_seconds);

/// Checks the cache's consistency: every node record parses and every object it names exists
/// and hashes to its name. Returns one message per problem (empty when consistent). Used by
/// crash tests; reads only.
std::vector<std::string> verify_cache(const std::filesystem::path& cache_dir);

}  // namespace relight::core
