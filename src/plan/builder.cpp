#include "plan/builder.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <variant>

#include "base/strings.h"

namespace relight::plan {

namespace {

using nlohmann::json;

/// A planner bug: std::logic_error (exit 2) naming the node and its kind.
template <typename... Args>
[[noreturn]] void planner_bug(std::string_view id, std::string_view kind,
                              fmt::format_string<Args...> format, Args&&... args) {
  throw std::logic_error(fmt::format("planner bug: node '{}' (kind {}): {}", id, kind,
                                     fmt::format(format, std::forward<Args>(args)...)));
}

template <typename T>
std::vector<std::string> names_of(std::span<const T> decls) {
  std::vector<std::string> v;
  for (const T& d : decls) v.emplace_back(d.name);
  return v;
}

const char* arity_name(stages::Arity a) {
  switch (a) {
    case stages::Arity::one:
      return "exactly one ref";
    case stages::Arity::optional:
      return "at most one ref";
    case stages::Arity::many:
      return "at least one ref";
    case stages::Arity::any:
      break;
  }
  return "any number of refs";
}

bool arity_fits(stages::Arity a, std::size_t n) {
  switch (a) {
    case stages::Arity::one:
      return n == 1;
    case stages::Arity::optional:
      return n <= 1;
    case stages::Arity::many:
      return n >= 1;
    case stages::Arity::any:
      break;
  }
  return true;
}

/// The declaration of the output of `producer` whose file is `file`, or nullptr.
const stages::OutputDecl* output_by_file(const stages::StageKind& producer,
                                         const std::string& file) {
  for (const stages::OutputDecl& o : producer.outputs) {
    if (!o.indexed && o.file == file) return &o;
    if (o.indexed) {
      // An indexed file matches its pattern's text around the index.
      const std::string pattern(o.file);
      const auto brace = pattern.find('{');
      const auto close = pattern.find('}', brace);
      if (brace == std::string::npos || close == std::string::npos) continue;
      const std::string head = pattern.substr(0, brace), tail = pattern.substr(close + 1);
      if (file.size() > head.size() + tail.size() && file.compare(0, head.size(), head) == 0 &&
          file.compare(file.size() - tail.size(), tail.size(), tail) == 0)
        return &o;
    }
  }
  return nullptr;
}

/// Whether an output of type `from` may feed a slot of type `to`: the same type; an env map
/// and an image are both linear images; a folder of frames is a list of images (evaluate's
/// truth may be another method's frames).
bool type_fits(stages::ArtifactType from, stages::ArtifactType to) {
  using T = stages::ArtifactType;
  const auto image_like = [](T t) { return t == T::image || t == T::envmap; };
  return from == to || (image_like(from) && image_like(to)) ||
         (from == T::frames && to == T::image);
}

/// Checks one slot of node `id` against its declaration.
void check_slot(const core::Graph& graph, std::string_view id, const stages::StageKind& kind,
                const Slot& slot) {
  const stages::SlotDecl* d = kind.slot(slot.name);
  if (d == nullptr)
    planner_bug(id, kind.name, "no input slot '{}' (declared: {})", slot.name,
                join(names_of(kind.inputs), ", "));
  if (!arity_fits(d->arity, slot.refs.size()))
    planner_bug(id, kind.name, "slot '{}' takes {}, given {}", slot.name, arity_name(d->arity),
                slot.refs.size());
  for (const core::InputRef& r : slot.refs) {
    const auto* o = std::get_if<core::NodeOutputRef>(&r);
    if (o == nullptr) continue;
    const core::Node* from = graph.find(o->node);
    if (from == nullptr)
      planner_bug(id, kind.name, "slot '{}' reads node '{}', which is not in the graph yet",
                  slot.name, o->node);
    const stages::StageKind& pk = declared_kind(from->kind, from->id);
    const stages::OutputDecl* od = output_by_file(pk, o->output);
    if (od == nullptr || std::find(from->outputs.begin(), from->outputs.end(), o->output) ==
                             from->outputs.end())
      planner_bug(id, kind.name, "slot '{}' reads '{}' of node '{}', which it does not write",
                  slot.name, o->output, o->node);
    if (!type_fits(od->type, d->type))
      planner_bug(id, kind.name, "slot '{}' takes another artifact type than output '{}' of "
                  "node '{}' ({}) holds", slot.name, od->name, o->node, pk.name);
  }
}

}  // namespace

const stages::StageKind& declared_kind(std::string_view kind, std::string_view what) {
  const stages::StageKind* k = stages::find_stage_kind(kind);
  if (k == nullptr) {
    std::vector<std::string> names;
    for (const stages::StageKind* s : stages::stage_kinds()) names.emplace_back(s->name);
    throw std::logic_error(fmt::format("planner bug: node '{}': unknown stage kind '{}'{}", what,
                                       kind, did_you_mean(kind, names)));
  }
  return *k;
}

const stages::OutputDecl& declared_output(const core::Node& node, const std::string& file) {
  const stages::StageKind& kind = declared_kind(node.kind, node.id);
  const stages::OutputDecl* d = output_by_file(kind, file);
  if (d == nullptr) planner_bug(node.id, kind.name, "no declared output writes '{}'", file);
  return *d;
}

std::optional<std::string> output_file(const core::Node& node, std::string_view name, int k) {
  const stages::StageKind& kind = declared_kind(node.kind, node.id);
  const stages::OutputDecl* d = kind.output(name);
  if (d == nullptr)
    planner_bug(node.id, kind.name, "no output '{}' (declared: {})", name,
                join(names_of(kind.outputs), ", "));
  const std::string file = d->indexed ? d->file_of(k) : std::string(d->file);
  if (std::find(node.outputs.begin(), node.outputs.end(), file) == node.outputs.end())
    return std::nullopt;
  return file;
}

NodeHandle::NodeHandle(const core::Graph& graph, std::string id, const stages::StageKind& kind)
    : graph_(&graph), id_(std::move(id)), kind_(&kind) {}

const stages::OutputDecl& NodeHandle::decl(std::string_view name) const {
  const stages::OutputDecl* d = kind_->output(name);
  if (d == nullptr)
    planner_bug(id_, kind_->name, "no output '{}' (declared: {})", name,
                join(names_of(kind_->outputs), ", "));
  return *d;
}

void NodeHandle::require_file(const std::string& file, std::string_view name) const {
  const core::Node* n = graph_->find(id_);
  if (n == nullptr || std::find(n->outputs.begin(), n->outputs.end(), file) == n->outputs.end())
    planner_bug(id_, kind_->name, "output '{}' ({}) is not produced by this node", name, file);
}

core::InputRef NodeHandle::out(std::string_view name) const {
  const stages::OutputDecl& d = decl(name);
  if (d.indexed) planner_bug(id_, kind_->name, "output '{}' is indexed: give the index", name);
  const std::string file(d.file);
  require_file(file, name);
  return core::output_of(id_, file);
}

core::InputRef NodeHandle::out(std::string_view name, int k) const {
  const stages::OutputDecl& d = decl(name);
  if (!d.indexed) planner_bug(id_, kind_->name, "output '{}' is not indexed", name);
  const std::string file = d.file_of(k);
  require_file(file, name);
  return core::output_of(id_, file);
}

std::vector<core::InputRef> NodeHandle::outs(std::string_view name) const {
  const stages::OutputDecl& d = decl(name);
  if (!d.indexed) planner_bug(id_, kind_->name, "output '{}' is not indexed", name);
  const core::Node* n = graph_->find(id_);
  std::vector<core::InputRef> refs;
  for (int k = 0; n != nullptr; ++k) {
    const std::string file = d.file_of(k);
    if (std::find(n->outputs.begin(), n->outputs.end(), file) == n->outputs.end()) break;
    refs.push_back(core::output_of(id_, file));
  }
  return refs;
}

bool NodeHandle::has(std::string_view name) const {
  const stages::OutputDecl& d = decl(name);
  const core::Node* n = graph_->find(id_);
  const std::string file = d.indexed ? d.file_of(0) : std::string(d.file);
  return n != nullptr && std::find(n->outputs.begin(), n->outputs.end(), file) != n->outputs.end();
}

void NodeHandle::publish(core::Graph& graph, std::string_view name,
                         std::filesystem::path to) const {
  graph.publish(id_, std::get<core::NodeOutputRef>(out(name)).output, std::move(to));
}

void NodeHandle::publish(core::Graph& graph, std::string_view name, int k,
                         std::filesystem::path to) const {
  graph.publish(id_, std::get<core::NodeOutputRef>(out(name, k)).output, std::move(to));
}

NodeHandle NodeBuilder::add(std::string_view kind_name, std::string id, json params,
                            std::vector<Slot> slots, std::string loc,
                            const OutputChoice& outputs) {
  id = prefix_ + id;
  const stages::StageKind& kind = declared_kind(kind_name, id);
  core::Node n;
  n.id = id;
  n.kind = std::string(kind.name);
  n.version = kind.version;
  n.location = std::move(loc);
  if (!params.is_object()) planner_bug(id, kind.name, "params must be an object");
  for (const auto& [key, value] : params.items()) {
    const stages::ParamDecl* p = kind.param(key);
    if (p == nullptr)
      planner_bug(id, kind.name, "no param '{}'{}", key, did_you_mean(key, names_of(kind.params)));
    if (p->planner)
      planner_bug(id, kind.name, "param '{}' is read by the planner and never reaches the stage",
                  key);
  }
  n.params = std::move(params);
  std::set<std::string> given;
  for (Slot& s : slots) {
    if (!given.insert(s.name).second) planner_bug(id, kind.name, "slot '{}' given twice", s.name);
    check_slot(*graph_, id, kind, s);
    if (!s.refs.empty()) n.inputs.push_back({std::move(s.name), std::move(s.refs)});
  }
  for (const stages::SlotDecl& d : kind.inputs)
    if ((d.arity == stages::Arity::one || d.arity == stages::Arity::many) &&
        !given.count(std::string(d.name)))
      planner_bug(id, kind.name, "required slot '{}' is not given", d.name);
  for (const std::string& o : outputs.optional) {
    const stages::OutputDecl* d = kind.output(o);
    if (d == nullptr || !d->optional)
      planner_bug(id, kind.name, "'{}' is not an optional output (declared: {})", o,
                  join(names_of(kind.outputs), ", "));
  }
  for (const auto& [o, count] : outputs.counts) {
    const stages::OutputDecl* d = kind.output(o);
    if (d == nullptr || !d->indexed)
      planner_bug(id, kind.name, "'{}' is not an indexed output (declared: {})", o,
                  join(names_of(kind.outputs), ", "));
    if (count < 0) planner_bug(id, kind.name, "indexed output '{}' has count {}", o, count);
  }
  for (const stages::OutputDecl& d : kind.outputs) {
    const std::string name(d.name);
    if (d.indexed) {
      const auto it = outputs.counts.find(name);
      if (it == outputs.counts.end())
        planner_bug(id, kind.name, "indexed output '{}' needs a count", name);
      for (int k = 0; k < it->second; ++k) n.outputs.push_back(d.file_of(k));
    } else if (!d.optional || std::find(outputs.optional.begin(), outputs.optional.end(),
                                        name) != outputs.optional.end()) {
      n.outputs.emplace_back(d.file);
    }
  }
  graph_->add(std::move(n));
  return NodeHandle(*graph_, std::move(id), kind);
}

NodeHandle NodeBuilder::node(std::string_view id) const {
  const core::Node* n = graph_->find(prefix_ + std::string(id));
  if (n == nullptr)
    throw std::logic_error(fmt::format("planner bug: no node '{}' in the graph", id));
  return NodeHandle(*graph_, n->id, declared_kind(n->kind, n->id));
}

}  // namespace relight::plan
