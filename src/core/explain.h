#pragma once
/// The dirty/explain logic of the executor: a node's key, and whether (and why) a node is stale,
/// with the detail that names which part changed ("weighting: \"hat\" -> \"tent\"", "slot
/// 'brackets': c/0.png"), ninja's `-d explain`. Internal to src/core.
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>
#include <filesystem>
#include <map>

#include "core/cache.h"
#include "core/executor.h"
#include "core/graph.h"

namespace relight::core {

/// The inputs of one node as the cache sees them.
struct ResolvedInputs {
  /// Per slot: (slot name, [(ref description, content token)]).
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> refs;
  std::map<std::string, std::vector<std::filesystem::path>> paths;
};

/// Whether a node is stale, and why.
struct Decision {
  Reason reason = Reason::new_node;
  std::string detail;
  std::optional<NodeRecord> record;  ///< set when up to date
  std::string damaged;               ///< output_damaged: the output whose object was evicted
};

/// The node key: xxh3-128 over kind, version, params, declared outputs and input hashes.
std::string compute_key(const Node& n, const ResolvedInputs& in);

/// "a: 1 -> 2, b added: 3, c removed (was 4)" (at most three parts, then "and N more").
std::string params_diff(const nlohmann::json& before, const nlohmann::json& after);

/// The first input that differs from the id record's ("slot 'brackets': c/0.png"), or "".
std::string inputs_diff(const IdRecord& before, const ResolvedInputs& now);

/// Whether node `n` with key `key` is up to date in `cache`, else why it runs (`force`: the
/// kinds and ids of --force). `verify`: a cached node's output objects are rehashed
/// (Cache::verify_object) and a damaged one is evicted, making the node run (output_damaged);
/// plans (status, --dry-run) only check that the objects are present.
Decision decide(const Node& n, const std::string& key, const ResolvedInputs& in, Cache& cache,
                const std::set<std::string>& force, bool verify);

/// Why node `n` would run when an upstream node (`stale_dep`) would run first and its key cannot
/// be computed yet: a reason known without the key (forced, new, version or params changed),
/// else maybe_run ("reruns only if its output changes").
struct StaleUpstream {
  NodeState state = NodeState::would_run;
  Reason reason = Reason::new_node;
  std::string detail;
};
StaleUpstream explain_stale_upstream(const Node& n, const std::string& stale_dep, Cache& cache,
                                     const std::set<std::string>& force);

/// The id record of node `n` for key `key`.
IdRecord make_id_record(const Node& n, const std::string& key, const ResolvedInputs& in);

}  // namespace relight::core
