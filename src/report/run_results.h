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
#include <string_view>
#include <vector>

#include "core/graph.h"

namespace relight::report {

/// An output of one node: the node's id and the file its stage kind declares for the output
/// (stages::StageKind::output), which is how run.json and the graph name it.
struct Artifact {
  std::string node;
  std::string file;
};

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

  /// Output `output` (a declared output name, e.g. "envmap") of node `id`: nullopt when the
  /// node is not in the graph or its stage kind declares no such output.
  std::optional<Artifact> artifact(const std::string& id, std::string_view output) const;
  /// Whether node `n`'s kind declares output `output` and the node lists its file.
  bool writes(const core::Node& n, std::string_view output) const;
  /// The first of `anc` (graph indices) that writes output `output` (see writes()).
  std::optional<Artifact> nearest_with(const std::vector<std::size_t>& anc,
                                       std::string_view output) const;
  /// The weights relight node `relight_id` uses: the output feeding its "weights" slot, else
  /// the "weights" output of the nearest of `anc` writing one.
  std::optional<Artifact> weights_of(const std::vector<std::size_t>& anc,
                                     const std::string& relight_id) const;

  /// The object of `a` when the run produced it (ran / cached and the object exists).
  std::optional<std::filesystem::path> path(const Artifact& a) const {
    return output(a.node, a.file);
  }
  /// Why `a` is not available, in words.
  std::string why_missing(const Artifact& a) const { return why_missing(a.node, a.file); }
  /// Where `a` is published, relative to out_dir (empty: it is not).
  std::string published_path(const Artifact& a) const { return published_path(a.node, a.file); }

  /// Output file `file` of node `id` when the run produced it (ran / cached, object exists).
  std::optional<std::filesystem::path> output(const std::string& id, const std::string& file) const;
  /// Why output file `file` of node `id` is not available, in words.
  std::string why_missing(const std::string& id, const std::string& file) const;
  /// The nodes node `index` depends on, directly or not, in BFS order (nearest first).
  std::vector<std::size_t> ancestors(std::size_t index) const;
  /// Names of the basis images (the stack's inputs, in order) behind relight node `relight_id`.
  std::vector<std::string> basis_labels(const std::string& relight_id) const;
  /// Where output file `file` of node `id` is published, relative to out_dir (empty: it is not).
  std::string published_path(const std::string& id, const std::string& file) const;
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
