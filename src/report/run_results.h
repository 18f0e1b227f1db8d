#pragma once
/// What the run report reads: run.json (every node's state, reason, timing and output objects
/// in the cache), the planned stage graph (which node feeds which, what is published where)
/// and the artifact files themselves (JSON documents and float arrays). Reading never throws
/// for a missing or corrupt artifact: the caller gets the reason in words.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/graph.h"

namespace relight::report {

/// One node of run.json.
struct NodeRun {
  nlohmann::json j;                                  ///< the node's run.json entry
  std::map<std::string, std::filesystem::path> out;  ///< output name -> object (ran/cached)
  std::string state;                                 ///< ran, cached, failed, skipped...
};

/// A run's results: run.json of `out_dir` with its output objects in `cache_dir`, and `graph`.
class RunResults {
 public:
  /// Reads out_dir/run.json; loaded() says whether it holds a node list.
  RunResults(const core::Graph& graph, std::filesystem::path out_dir,
             std::filesystem::path cache_dir);

  bool loaded() const { return load_error_.empty(); }
  /// Why run.json could not be read (empty when loaded()).
  const std::string& load_error() const { return load_error_; }
  const nlohmann::json& run() const { return run_; }  ///< run.json
  const core::Graph& graph() const { return graph_; }
  const std::filesystem::path& out_dir() const { return out_dir_; }

  /// Output `name` of node `id` when the run produced it (ran / cached and the object exists).
  std::optional<std::filesystem::path> output(const std::string& id, const std::string& name) const;
  /// Why output `name` of node `id` is not available, in words.
  std::string why_missing(const std::string& id, const std::string& name) const;
  /// The nodes node `index` depends on, directly or not, in BFS order (nearest first).
  std::vector<std::size_t> ancestors(std::size_t index) const;
  /// The first of `anc` (graph indices) that declares output `output`.
  std::optional<std::string> nearest_with(const std::vector<std::size_t>& anc,
                                          const std::string& output) const;
  /// The node whose weights relight node `relight_id` uses: its "weights" slot, else the
  /// nearest of `anc` writing weights.rla.
  std::optional<std::string> weights_node(const std::vector<std::size_t>& anc,
                                          const std::string& relight_id) const;
  /// Names of the basis images (the stack's inputs, in order) behind relight node `relight_id`.
  std::vector<std::string> basis_labels(const std::string& relight_id) const;
  /// Where output `output` of node `id` is published, relative to out_dir (empty: it is not).
  std::string published_path(const std::string& id, const std::string& output) const;
  /// A relative link to a published file or folder, or plain text when it does not exist.
  std::string link(const std::string& rel, bool dir = false) const;

 private:
  const core::Graph& graph_;
  std::filesystem::path out_dir_, cache_dir_;
  nlohmann::json run_;
  std::map<std::string, NodeRun> nodes_;
  std::string load_error_;
};

/// A short name for what an input ref stands for: a source file's stem, else the distinctive
/// part of the node id ("office/sub/right_window_full/object" -> "right_window_full"), or the
/// output's stem for a node of many outputs.
std::string ref_label(const core::InputRef& r);

/// JSON file `p`, or nullopt with `why` set ("FILE: parse error").
std::optional<nlohmann::json> read_json(const std::filesystem::path& p, std::string& why);

/// A small float array blob read fully (shape and values, f16 widened).
struct Array {
  std::vector<std::uint64_t> shape;
  std::vector<float> v;
};

/// Array blob `p`, or nullopt with `why` set.
std::optional<Array> read_array(const std::filesystem::path& p, std::string& why);

}  // namespace relight::report
