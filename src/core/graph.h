#pragma once
/// The stage graph: nodes (one stage invocation each), their inputs (source files or outputs of
/// other nodes) and their declared outputs. The graph knows nothing about images, YAML or the
/// cache: planners (src/cli/plan_<kind>.cpp) build it, the Executor (executor.h) runs it.
///
/// Typical use by a planner:
///
///     core::Graph g;
///     core::Node& hdr = g.add({.id = "hdr/cond3", .kind = "hdr_merge", .version = 1,
///                              .params = {{"weighting", "hat"}},
///                              .inputs = {{"brackets", {core::source("c/0.png"),
///                                                       core::source("c/1.png")}}},
///                              .outputs = {"radiance.exr"},
///                              .location = "captures/egg.yaml:12:3"});
///     g.add({.id = "probe/cond3", ..., .inputs = {{"radiance", {core::output_of(hdr.id,
///            "radiance.exr")}}}, ...});
///     g.publish("relight/grace", "frames/", "frames/grace");   // DIR/frames/grace/...
#include <cstddef>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace relight::core {

/// A file named by a manifest, hashed by content (with a stat cache). Relative paths are taken
/// relative to the current directory when the graph runs: planners should pass absolute paths
/// or paths already resolved against the manifest's folder.
struct SourceRef {
  std::filesystem::path path;
  bool operator==(const SourceRef&) const = default;
};

/// Output `output` (a declared output name, e.g. "radiance.exr" or "frames/") of node `node`.
struct NodeOutputRef {
  std::string node;
  std::string output;
  bool operator==(const NodeOutputRef&) const = default;
};

/// One input of a slot: a source file or another node's output.
using InputRef = std::variant<SourceRef, NodeOutputRef>;

/// Shorthand for a source-file input.
inline InputRef source(std::filesystem::path path) { return SourceRef{std::move(path)}; }
/// Shorthand for an input that is output `output` of node `node`.
inline InputRef output_of(std::string node, std::string output) {
  return NodeOutputRef{std::move(node), std::move(output)};
}

/// A named input slot holding an ordered list of refs (e.g. "brackets": one file per exposure).
/// The stage sees the slot as a list of paths in the same order.
struct InputSlot {
  std::string name;
  std::vector<InputRef> refs;
};

/// One stage invocation.
struct Node {
  /// Unique in the graph; stable across runs for the same manifest entity (e.g. "hdr/cond3"),
  /// because the cache remembers "the last key of node id X" to explain why X is stale.
  std::string id;
  std::string kind;  ///< stage kind name (src/stages/registry.cpp), e.g. "hdr_merge"
  int version = 0;   ///< the stage kind's version; part of the node key
  /// Params as JSON (objects are key-sorted, so dump() is canonical); part of the node key.
  /// Must not hold NaN or Inf (Graph::validate fails).
  nlohmann::json params = nlohmann::json::object();
  /// Input slots in a fixed order (the key hashes them in this order). Slot names are unique.
  std::vector<InputSlot> inputs;
  /// Declared outputs: plain file names with their extension ("radiance.exr"), or a directory
  /// when the name ends in '/' ("frames/"). The stage must write each one into its output dir.
  std::vector<std::string> outputs;
  /// Where the node came from, for messages: "pipelines/office_room.yaml:12:3" (may be empty).
  std::string location;
};

/// A declared output copied to the user's output folder after a successful run.
struct Publication {
  NodeOutputRef from;
  /// Destination relative to the output folder. A directory output is published as a folder.
  std::filesystem::path to;
};

/// A validated-on-demand collection of nodes. Owns its nodes; ids are unique.
class Graph {
 public:
  /// Adds a node and returns it (the reference stays valid until the next add()). Throws
  /// std::invalid_argument when the id is empty or already used (a planner bug, not a user
  /// error).
  const Node& add(Node node);

  /// Declares that output `output` of node `node` is published to `to` (relative to --out).
  /// Checked by validate().
  void publish(std::string node, std::string output, std::filesystem::path to);

  /// All nodes in insertion order.
  const std::vector<Node>& nodes() const { return nodes_; }
  /// All publications in declaration order.
  const std::vector<Publication>& publications() const { return publications_; }
  /// The node with id `id`, or nullptr.
  const Node* find(std::string_view id) const;
  /// Index of node `id` in nodes(); throws std::out_of_range when absent.
  std::size_t index_of(std::string_view id) const;

  /// Checks that every NodeOutputRef names an existing node and one of its declared outputs,
  /// that outputs are declared once per node and are valid names (no '/', '..' or leading '.'
  /// except a single trailing '/'), that slot names are unique per node, that params hold no
  /// NaN/Inf, that publications name declared outputs with relative destinations without
  /// '..', that no two publications share a destination, and that there is no cycle. Throws
  /// UserError naming the node (and its location) and the problem.
  void validate() const;

  /// Node indices in a topological order (inputs before their users; ties broken by insertion
  /// order, so the order is deterministic). Throws UserError on a cycle, naming its nodes.
  std::vector<std::size_t> topological_order() const;

  /// Indices of the nodes that node `index` reads from (deduplicated, sorted).
  std::vector<std::size_t> dependencies(std::size_t index) const;

  /// Graphviz DOT text of the graph: one box per node (id and kind), one edge per input ref
  /// labelled "slot" (source files as ellipses).
  std::string to_dot() const;
  /// Plain text, in topological order: "id (kind) -> outputs", then one indented line per slot
  /// "slot: refs..." (a slot of more than 6 refs shows the first 3, "...", the last and the
  /// count).
  std::string to_text() const;

 private:
  std::vector<Node> nodes_;
  std::map<std::string, std::size_t, std::less<>> index_;
  std::vector<Publication> publications_;
};

/// Human-readable form of a ref for messages: the source path, or "node:output".
std::string describe(const InputRef& ref);

}  // namespace relight::core
