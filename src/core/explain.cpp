// The dirty/explain logic (explain.h): node keys and why a node is stale.
#include "core/explain.h"

#include <fmt/format.h>

#include "base/strings.h"
#include "core/hash.h"

namespace relight::core {

namespace {

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  if (j.is_object() && !j.empty()) {
    for (const auto& [k, v] : j.items()) flatten(v, prefix.empty() ? k : prefix + "." + k, out);
    return;
  }
  out[prefix.empty() ? "(params)" : prefix] = j.dump();
}


/// "--force ID" or "--force KIND" when --force names node `n`, else "".
std::string forced_by(const Node& n, const std::set<std::string>& force) {
  if (force.count(n.id) != 0) return "--force " + n.id;
  if (force.count(n.kind) != 0) return "--force " + n.kind;
  return "";
}

/// Sets a reason known without the node key and returns true: `forced`, else from the id record
/// a new node, another stage kind (when `check_kind`), version or params. False otherwise (then
/// `idr` is set).
bool reason_before_key(const Node& n, const std::optional<IdRecord>& idr,
                       const std::string& forced, bool check_kind, Reason& reason,
                       std::string& detail) {
  if (!forced.empty()) {
    reason = Reason::forced;
    detail = forced;
  } else if (!idr) {
    reason = Reason::new_node;
  } else if (check_kind && idr->kind != n.kind) {
    reason = Reason::other_changed;
    detail = fmt::format("stage kind {} -> {}", idr->kind, n.kind);
  } else if (idr->version != n.version) {
    reason = Reason::version_changed;
    detail = fmt::format("{} version {} -> {}", n.kind, idr->version, n.version);
  } else if (idr->params != n.params) {
    reason = Reason::params_changed;
    detail = params_diff(idr->params, n.params);
  } else {
    return false;
  }
  return true;
}

}  // namespace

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
                const std::set<std::string>& force, bool verify) {
  Decision d;
  const std::string forced = forced_by(n, force);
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
    if (!forced.empty()) {
      d.reason = Reason::forced;
      d.detail = forced;
    } else if (missing.empty()) {
      if (verify)
        for (const auto& o : n.outputs)
          if (!cache.verify_object(rec->outputs.at(o))) {
            cache.evict_object(rec->outputs.at(o));
            d.reason = Reason::output_damaged;
            d.damaged = o;
            d.detail = fmt::format("output '{}' no longer matched its hash; evicted", o);
            return d;
          }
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
  std::optional<IdRecord> idr = cache.read_id_record(n.id);
  if (reason_before_key(n, idr, forced, true, d.reason, d.detail)) return d;
  if (std::string diff = inputs_diff(*idr, in); !diff.empty()) {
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

StaleUpstream explain_stale_upstream(const Node& n, const std::string& stale_dep, Cache& cache,
                                     const std::set<std::string>& force) {
  StaleUpstream r;
  if (reason_before_key(n, cache.read_id_record(n.id), forced_by(n, force), false, r.reason,
                        r.detail))
    return r;  // would_run
  r.state = NodeState::maybe_run;
  r.reason = Reason::input_changed;
  r.detail =
      fmt::format("node '{}' upstream would run; reruns only if its output changes", stale_dep);
  return r;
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

}  // namespace relight::core
