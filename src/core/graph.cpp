#include "core/graph.h"

#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <set>
#include <stdexcept>

#include "base/error.h"

namespace relight::core {

namespace {

std::string where(const Node& n) {
  return n.location.empty() ? fmt::format("node '{}'", n.id)
                            : fmt::format("{}: node '{}'", n.location, n.id);
}

bool finite_json(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_structured())
    for (const auto& v : j)
      if (!finite_json(v)) return false;
  return true;
}

bool valid_output_name(const std::string& name) {
  std::string base = name;
  if (!base.empty() && base.back() == '/') base.pop_back();
  if (base.empty() || base.front() == '.') return false;
  return base.find('/') == std::string::npos && base.find('\\') == std::string::npos &&
         base.find('\0') == std::string::npos;
}

std::string dot_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string describe(const InputRef& ref) {
  if (const auto* s = std::get_if<SourceRef>(&ref)) return s->path.string();
  const auto& o = std::get<NodeOutputRef>(ref);
  return o.node + ":" + o.output;
}

const Node& Graph::add(Node node) {
  if (node.id.empty()) throw std::invalid_argument("graph node without an id");
  if (index_.count(node.id) != 0)
    throw std::invalid_argument("graph node id '" + node.id + "' added twice");
  index_.emplace(node.id, nodes_.size());
  nodes_.push_back(std::move(node));
  return nodes_.back();
}

void Graph::publish(std::string node, std::string output, std::filesystem::path to) {
  publications_.push_back({{std::move(node), std::move(output)}, std::move(to)});
}

const Node* Graph::find(std::string_view id) const {
  auto it = index_.find(id);
  return it == index_.end() ? nullptr : &nodes_[it->second];
}

std::size_t Graph::index_of(std::string_view id) const {
  auto it = index_.find(id);
  if (it == index_.end()) throw std::out_of_range("no graph node '" + std::string(id) + "'");
  return it->second;
}

std::vector<std::size_t> Graph::dependencies(std::size_t index) const {
  std::set<std::size_t> deps;
  for (const auto& slot : nodes_.at(index).inputs)
    for (const auto& ref : slot.refs)
      if (const auto* o = std::get_if<NodeOutputRef>(&ref)) {
        auto it = index_.find(o->node);
        if (it != index_.end()) deps.insert(it->second);
      }
  return {deps.begin(), deps.end()};
}

void Graph::validate() const {
  for (const Node& n : nodes_) {
    if (n.kind.empty()) fail("{}: the node has no stage kind", where(n));
    std::set<std::string> outs;
    for (const auto& o : n.outputs) {
      if (!valid_output_name(o))
        fail("{}: output name '{}' is not a plain file name (or a folder name ending in '/')",
             where(n), o);
      if (!outs.insert(o).second) fail("{}: output '{}' is declared twice", where(n), o);
    }
    if (!finite_json(n.params)) fail("{}: params hold NaN or Inf: {}", where(n), n.params.dump());
    std::set<std::string> slots;
    for (const auto& slot : n.inputs) {
      if (!slots.insert(slot.name).second)
        fail("{}: input slot '{}' is declared twice", where(n), slot.name);
      for (const auto& ref : slot.refs) {
        if (const auto* s = std::get_if<SourceRef>(&ref)) {
          if (s->path.empty()) fail("{}: input slot '{}' names an empty path", where(n), slot.name);
          continue;
        }
        const auto& o = std::get<NodeOutputRef>(ref);
        const Node* up = find(o.node);
        if (up == nullptr)
          fail("{}: input slot '{}' reads from node '{}', which is not in the graph", where(n),
               slot.name, o.node);
        if (std::find(up->outputs.begin(), up->outputs.end(), o.output) == up->outputs.end())
          fail("{}: input slot '{}' reads output '{}' of node '{}', which declares no such output",
               where(n), slot.name, o.output, o.node);
      }
    }
  }
  std::set<std::string> dests;
  for (const auto& p : publications_) {
    const Node* n = find(p.from.node);
    if (n == nullptr)
      fail("publication of '{}': no node '{}' in the graph", p.to.string(), p.from.node);
    if (std::find(n->outputs.begin(), n->outputs.end(), p.from.output) == n->outputs.end())
      fail("{}: published output '{}' is not declared by the node", where(*n), p.from.output);
    if (p.to.empty() || p.to.is_absolute())
      fail("{}: publication destination '{}' must be a relative path", where(*n), p.to.string());
    for (const auto& part : p.to)
      if (part == "..")
        fail("{}: publication destination '{}' must not contain '..'", where(*n), p.to.string());
    if (!dests.insert(p.to.lexically_normal().generic_string()).second)
      fail("{}: two outputs are published to '{}'", where(*n), p.to.string());
  }
  topological_order();
}

std::vector<std::size_t> Graph::topological_order() const {
  const std::size_t n = nodes_.size();
  std::vector<std::vector<std::size_t>> users(n);
  std::vector<std::size_t> pending(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t d : dependencies(i)) {
      users[d].push_back(i);
      ++pending[i];
    }
  std::priority_queue<std::size_t, std::vector<std::size_t>, std::greater<>> ready;
  for (std::size_t i = 0; i < n; ++i)
    if (pending[i] == 0) ready.push(i);
  std::vector<std::size_t> order;
  order.reserve(n);
  while (!ready.empty()) {
    std::size_t i = ready.top();
    ready.pop();
    order.push_back(i);
    for (std::size_t u : users[i])
      if (--pending[u] == 0) ready.push(u);
  }
  if (order.size() != n) {
    std::vector<std::string> cyc;
    for (std::size_t i = 0; i < n; ++i)
      if (pending[i] != 0) cyc.push_back(nodes_[i].id);
    fail("the stage graph has a cycle through nodes '{}'", fmt::join(cyc, "', '"));
  }
  return order;
}

std::string Graph::to_dot() const {
  std::string out = "digraph relight {\n  rankdir=LR;\n  node [shape=box, fontsize=10];\n";
  std::set<std::string> sources;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    out += fmt::format("  n{} [label={}];\n", i, dot_quote(n.id + "\n" + n.kind));
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    for (const auto& slot : nodes_[i].inputs)
      for (const auto& ref : slot.refs) {
        if (const auto* s = std::get_if<SourceRef>(&ref)) {
          const std::string name = s->path.string();
          if (sources.insert(name).second)
            out += fmt::format("  {} [shape=ellipse, label={}];\n", dot_quote("src:" + name),
                               dot_quote(s->path.filename().string()));
          out += fmt::format("  {} -> n{} [label={}];\n", dot_quote("src:" + name), i,
                             dot_quote(slot.name));
        } else {
          const auto& o = std::get<NodeOutputRef>(ref);
          out +=
              fmt::format("  n{} -> n{} [label={}];\n", index_.at(o.node), i, dot_quote(slot.name));
        }
      }
  }
  return out + "}\n";
}

std::string Graph::to_text() const {
  std::string out;
  for (std::size_t i : topological_order()) {
    const Node& n = nodes_[i];
    out += fmt::format("{} ({})", n.id, n.kind);
    if (!n.outputs.empty()) {
      out += " ->";
      for (const auto& o : n.outputs) out += fmt::format(" {}", o);
    }
    out += "\n";
    for (const auto& slot : n.inputs) {
      out += fmt::format("    {}:", slot.name);
      // Long slots (253 light-stage images) are abbreviated so each node stays readable.
      const std::size_t shown = slot.refs.size() > 6 ? 3 : slot.refs.size();
      for (std::size_t k = 0; k < shown; ++k) out += fmt::format(" {}", describe(slot.refs[k]));
      if (shown < slot.refs.size())
        out += fmt::format(" ... {} ({} inputs)", describe(slot.refs.back()), slot.refs.size());
      out += "\n";
    }
  }
  return out;
}

}  // namespace relight::core
