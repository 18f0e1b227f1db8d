#pragma once
/// The planners' only way to add a node: NodeBuilder checks every node against its stage
/// kind's declaration (stages/stage.h) when the plan is made. A slot the kind does not
/// declare, the wrong number of refs in a slot, a required slot left out, an output of the
/// wrong artifact type fed to a slot, a param the kind does not take, or an output name it
/// does not declare is a planner bug: an internal error (std::logic_error, exit 2) naming the
/// node and its kind, never a missing file at run time. The node's declared outputs come from
/// the declaration, so no planner writes an output file name:
///
///     NodeBuilder b(plan.graph);
///     NodeHandle hdr = b.add("hdr_merge", "hdr/c3", params, {{"brackets", files}}, loc);
///     NodeHandle probe = b.add("probe_unwrap", "probe/c3", up, {{"ball", {hdr.out("radiance")}}},
///                              loc);
///     hdr.publish("radiance", "hdr/c3.exr");
#include <filesystem>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/graph.h"
#include "stages/stage.h"

namespace relight::plan {

/// One input slot of a node being added: its declared name and its refs (an empty list for an
/// optional slot leaves the slot out).
struct Slot {
  std::string name;
  std::vector<core::InputRef> refs;
};

/// Which of a kind's outputs beyond the ones it always writes a node produces.
struct OutputChoice {
  /// Optional outputs the node writes (e.g. the stack's "pixels" for a compacted stack).
  std::vector<std::string> optional;
  /// Indexed outputs (a family of files, one per index) and how many files each has.
  std::map<std::string, int> counts;
};

/// A node of the graph, seen through its kind's declaration.
class NodeHandle {
 public:
  NodeHandle(const core::Graph& graph, std::string id, const stages::StageKind& kind);

  const std::string& id() const { return id_; }
  const stages::StageKind& kind() const { return *kind_; }

  /// Output `name` (a declared output name, e.g. "radiance") as an input ref. Internal error
  /// when the kind declares no such output, when it is indexed, or when this node does not
  /// produce it (an optional output it was not asked for).
  core::InputRef out(std::string_view name) const;
  /// File k of indexed output `name`.
  core::InputRef out(std::string_view name, int k) const;
  /// Every file of indexed output `name` that this node produces, in index order.
  std::vector<core::InputRef> outs(std::string_view name) const;
  /// Whether this node produces output `name` (an optional one may be left out).
  bool has(std::string_view name) const;

  /// Publishes output `name` to `to`, relative to --out.
  void publish(core::Graph& graph, std::string_view name, std::filesystem::path to) const;
  /// Publishes file k of indexed output `name` to `to`.
  void publish(core::Graph& graph, std::string_view name, int k, std::filesystem::path to) const;

 private:
  /// The declaration of output `name`; internal error when the kind has none.
  const stages::OutputDecl& decl(std::string_view name) const;
  /// Internal error unless this node produces `file`.
  void require_file(const std::string& file, std::string_view name) const;

  const core::Graph* graph_;
  std::string id_;
  const stages::StageKind* kind_;
};

/// Adds checked nodes to a graph (see the file comment).
class NodeBuilder {
 public:
  /// Adds to `graph`. With a `prefix` (e.g. "office/"), node ids are prefix + id (in add and
  /// node) and publications go under the folder prefix, so one planner's block can be planned
  /// twice into one graph.
  explicit NodeBuilder(core::Graph& graph, std::string prefix = "")
      : graph_(&graph), prefix_(std::move(prefix)) {}

  /// Adds node `id` of stage kind `kind` with `params`, input `slots` and manifest location
  /// `loc`; its outputs are the kind's declared outputs (every non-optional one, plus those
  /// `outputs` asks for). Internal error (naming the node and kind) when the node does not
  /// fit the declaration.
  NodeHandle add(std::string_view kind, std::string id, nlohmann::json params,
                 std::vector<Slot> slots, std::string loc, const OutputChoice& outputs = {});

  /// The handle of node `id` added before; internal error when there is none.
  NodeHandle node(std::string_view id) const;
  /// Whether node `id` exists.
  bool has(std::string_view id) const { return graph_->find(prefix_ + std::string(id)) != nullptr; }

  /// Publishes output `name` of `node` to `to` (relative to --out).
  void publish(const NodeHandle& node, std::string_view name, const std::filesystem::path& to) {
    node.publish(*graph_, name, published(to));
  }
  void publish(const NodeHandle& node, std::string_view name, int k,
               const std::filesystem::path& to) {
    node.publish(*graph_, name, k, published(to));
  }

  core::Graph& graph() { return *graph_; }

 private:
  std::filesystem::path published(const std::filesystem::path& to) const {
    return prefix_.empty() ? to : std::filesystem::path(prefix_) / to;
  }

  core::Graph* graph_;
  std::string prefix_;
};

/// The declaration of stage kind `kind` (the stages' kinds and synth's truth); internal error
/// naming `what` (e.g. the node id) when no kind has that name.
const stages::StageKind& declared_kind(std::string_view kind, std::string_view what);

/// The declaration of output file `file` of planned node `node` (an indexed output's file
/// matches its pattern), for readers of a graph (export, report) that find artifacts by kind
/// and output name. Internal error when the node's kind declares no such output.
const stages::OutputDecl& declared_output(const core::Node& node, const std::string& file);

/// The file of output `name` of planned node `node` when the node produces it (file k of an
/// indexed output), else nullopt; internal error when the kind declares no such output.
std::optional<std::string> output_file(const core::Node& node, std::string_view name, int k = 0);

}  // namespace relight::plan
