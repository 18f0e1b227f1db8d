#include "report/run_results.h"

#include <fmt/format.h>

#include <algorithm>
#include <deque>
#include <exception>
#include <set>
#include <system_error>
#include <utility>
#include <variant>

#include "base/files.h"
#include "io/image_io.h"
#include "report/html.h"
#include "stages/stage.h"

namespace relight::report {

namespace fs = std::filesystem;
using nlohmann::json;

std::optional<json> read_json(const fs::path& p, std::string& why) {
  try {
    return json::parse(read_file_text(p));
  } catch (const std::exception& e) {
    why = fmt::format("{}: {}", p.filename().string(), e.what());
    return std::nullopt;
  }
}

std::optional<Array> read_array(const fs::path& p, std::string& why) {
  try {
    io::MappedArray a(p);
    Array out;
    out.shape = a.shape();
    out.v.resize(static_cast<std::size_t>(a.element_count()));
    a.read_floats(0, out.v.size(), out.v.data());
    return out;
  } catch (const std::exception& e) {
    why = e.what();
    return std::nullopt;
  }
}

RunResults::RunResults(const core::Graph& graph, fs::path out_dir, fs::path cache_dir)
    : graph_(graph), out_dir_(std::move(out_dir)), cache_dir_(std::move(cache_dir)) {
  std::string why;
  auto j = read_json(out_dir_ / "run.json", why);
  if (!j || !j->is_object() || !j->contains("nodes") || !(*j)["nodes"].is_array()) {
    load_error_ = why.empty() ? "run.json has no node list" : why;
    return;
  }
  run_ = std::move(*j);
  for (const auto& n : run_["nodes"]) {
    NodeRun r;
    r.j = n;
    r.state = n.value("state", "");
    if ((r.state == "ran" || r.state == "cached") && n.contains("outputs") &&
        n["outputs"].is_object())
      for (const auto& [name, obj] : n["outputs"].items())
        if (obj.is_string() && !obj.get<std::string>().empty())
          r.out[name] = cache_dir_ / "objects" / obj.get<std::string>();
    nodes_[n.value("id", "")] = std::move(r);
  }
}

std::optional<fs::path> RunResults::output(const std::string& id, const std::string& name) const {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return std::nullopt;
  auto o = it->second.out.find(name);
  if (o == it->second.out.end()) return std::nullopt;
  std::error_code ec;
  if (!fs::exists(o->second, ec)) return std::nullopt;
  return o->second;
}

std::string RunResults::why_missing(const std::string& id, const std::string& name) const {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return fmt::format("node '{}' is not in this run", id);
  const NodeRun& n = it->second;
  if (n.state == "failed")
    return fmt::format("node '{}' failed: {}", id, n.j.value("error", std::string("?")));
  if (n.state == "skipped")
    return fmt::format("node '{}' was skipped: {}", id, n.j.value("error", std::string("?")));
  if (n.state != "ran" && n.state != "cached")
    return fmt::format("node '{}' did not run ({})", id, n.state);
  auto o = n.out.find(name);
  if (o == n.out.end()) return fmt::format("node '{}' has no output '{}'", id, name);
  return fmt::format("output '{}' of node '{}' is gone from the cache ({})", name, id,
                     o->second.string());
}

std::vector<std::size_t> RunResults::ancestors(std::size_t index) const {
  std::vector<std::size_t> order;
  std::set<std::size_t> seen{index};
  std::deque<std::size_t> q{index};
  while (!q.empty()) {
    const std::size_t i = q.front();
    q.pop_front();
    for (std::size_t d : graph_.dependencies(i))
      if (seen.insert(d).second) {
        order.push_back(d);
        q.push_back(d);
      }
  }
  return order;
}

std::optional<Artifact> RunResults::artifact(const std::string& id, std::string_view output) const {
  const core::Node* n = graph_.find(id);
  if (n == nullptr) return std::nullopt;
  const stages::StageKind* kind = stages::find_stage_kind(n->kind);
  const stages::OutputDecl* decl = kind == nullptr ? nullptr : kind->output(output);
  if (decl == nullptr || decl->indexed) return std::nullopt;
  return Artifact{id, std::string(decl->file)};
}

bool RunResults::writes(const core::Node& n, std::string_view output) const {
  const auto a = artifact(n.id, output);
  return a && std::find(n.outputs.begin(), n.outputs.end(), a->file) != n.outputs.end();
}

std::optional<Artifact> RunResults::nearest_with(const std::vector<std::size_t>& anc,
                                                 std::string_view output) const {
  for (std::size_t i : anc) {
    const core::Node& n = graph_.nodes()[i];
    if (writes(n, output)) return artifact(n.id, output);
  }
  return std::nullopt;
}

std::optional<Artifact> RunResults::weights_of(const std::vector<std::size_t>& anc,
                                               const std::string& relight_id) const {
  if (const core::Node* r = graph_.find(relight_id))
    for (const auto& slot : r->inputs)
      if (slot.name == "weights" && !slot.refs.empty())
        if (const auto* o = std::get_if<core::NodeOutputRef>(&slot.refs[0]))
          return artifact(o->node, "weights");
  return nearest_with(anc, "weights");
}

std::string ref_label(const core::InputRef& r) {
  if (const auto* s = std::get_if<core::SourceRef>(&r)) return s->path.stem().string();
  const auto& o = std::get<core::NodeOutputRef>(r);
  // "office/sub/right_window_full/object" -> "right_window_full"; "hdr/c3" -> "c3";
  // "probe/dark_room" -> "dark_room"; a node of many outputs ("simulate") -> the output's stem.
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (at <= o.node.size()) {
    const auto slash = std::min(o.node.find('/', at), o.node.size());
    parts.push_back(o.node.substr(at, slash - at));
    at = slash + 1;
  }
  while (parts.size() > 1 && (parts.back() == "object" || parts.back() == "probe"))
    parts.pop_back();
  if (parts.size() == 1) return fs::path(o.output).stem().string();
  return parts.back();
}

std::vector<std::string> RunResults::basis_labels(const std::string& relight_id) const {
  std::vector<std::string> labels;
  const core::Node* r = graph_.find(relight_id);
  if (r == nullptr) return labels;
  for (const auto& slot : r->inputs) {
    if (slot.name != "stack" || slot.refs.empty()) continue;
    const auto* o = std::get_if<core::NodeOutputRef>(&slot.refs[0]);
    if (o == nullptr) continue;
    const core::Node* st = graph_.find(o->node);
    if (st == nullptr || st->inputs.empty()) continue;
    for (const auto& ref : st->inputs[0].refs) labels.push_back(ref_label(ref));
  }
  return labels;
}

std::string RunResults::published_path(const std::string& id, const std::string& output) const {
  for (const auto& p : graph_.publications())
    if (p.from.node == id && p.from.output == output) return p.to.generic_string();
  return {};
}

std::string RunResults::link(const std::string& rel, bool dir) const {
  std::error_code ec;
  const std::string shown = esc(rel) + (dir ? "/" : "");
  if (rel.empty() || !fs::exists(out_dir_ / rel, ec)) return "<code>" + shown + "</code>";
  return "<a href=\"" + shown + "\">" + shown + "</a>";
}

}  // namespace relight::report
