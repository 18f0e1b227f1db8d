#include "manifest/decode.h"

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string_view>

#include "base/files.h"
#include "base/strings.h"
#include "io/input_file.h"

namespace relight::manifest::detail {
namespace {

// YAML 1.2 core schema resolution of plain scalars (https://yaml.org/spec/1.2.2/#103-core-schema),
// by hand: each check is one linear pass, never a backtracking regex.
bool digits(std::string_view s, bool (*is)(char)) {
  if (s.empty()) return false;
  for (char c : s)
    if (!is(c)) return false;
  return true;
}
bool dec(char c) { return c >= '0' && c <= '9'; }
bool oct(char c) { return c >= '0' && c <= '7'; }
bool hex(char c) { return dec(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); }
std::string_view unsigned_part(std::string_view s) {
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  return s;
}

// [-+]?[0-9]+ | 0o[0-7]+ | 0x[0-9a-fA-F]+
bool core_int(std::string_view s) {
  if (s.size() > 2 && s[0] == '0' && s[1] == 'o') return digits(s.substr(2), oct);
  if (s.size() > 2 && s[0] == '0' && s[1] == 'x') return digits(s.substr(2), hex);
  return digits(unsigned_part(s), dec);
}

bool inf_word(std::string_view s) { return s == ".inf" || s == ".Inf" || s == ".INF"; }
bool nan_word(std::string_view s) { return s == ".nan" || s == ".NaN" || s == ".NAN"; }

// [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)? | [-+]?\.(inf|Inf|INF) | \.(nan|NaN|NAN)
bool core_float(std::string_view s) {
  if (nan_word(s) || inf_word(unsigned_part(s))) return true;
  std::string_view b = unsigned_part(s);
  std::size_t i = 0, int_digits = 0, frac_digits = 0;
  while (i < b.size() && dec(b[i])) ++i, ++int_digits;
  if (i < b.size() && b[i] == '.') {
    ++i;
    while (i < b.size() && dec(b[i])) ++i, ++frac_digits;
    if (int_digits == 0 && frac_digits == 0) return false;
  } else if (int_digits == 0) {
    return false;
  }
  if (i < b.size() && (b[i] == 'e' || b[i] == 'E')) {
    ++i;
    if (i < b.size() && (b[i] == '-' || b[i] == '+')) ++i;
    std::size_t exp_digits = 0;
    while (i < b.size() && dec(b[i])) ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  return i == b.size();
}

bool is_bool_word(const std::string& s) {
  static const std::set<std::string> words = {"yes",  "Yes",  "YES",  "no",    "No",    "NO",
                                              "true", "True", "TRUE", "false", "False", "FALSE",
                                              "on",   "On",   "ON",   "off",   "Off",   "OFF"};
  return words.count(s) > 0;
}

bool bool_value(const std::string& s) {
  return s == "yes" || s == "Yes" || s == "YES" || s == "true" || s == "True" || s == "TRUE" ||
         s == "on" || s == "On" || s == "ON";
}

bool plain(const YAML::Node& node) { return node.Tag() == "?"; }

// The numeric value of a scalar that ytype() classed as integer or number (or that carries an
// !!int/!!float tag: whatever strtod makes of it, NaN when nothing).
double numeric_value(const std::string& s) {
  std::string_view body = unsigned_part(s);
  double sign = !s.empty() && s[0] == '-' ? -1 : 1;
  if (inf_word(body)) return sign * HUGE_VAL;
  if (nan_word(s)) return std::nan("");
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'o' || s[1] == 'x') && core_int(s))
    return static_cast<double>(std::strtoull(s.c_str() + 2, nullptr, s[1] == 'o' ? 8 : 16));
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? std::nan("") : v;
}

std::string range_text(double lo, double hi, bool lo_ex, bool hi_ex) {
  return fmt::format("{}{}, {}{}", lo_ex ? "(" : "[", lo, hi, hi_ex ? ")" : "]");
}

void collect(const YAML::Node& node, std::vector<YAML::Node>& out) {
  out.push_back(node);
  if (node.IsSequence() || node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (node.IsMap()) {
        collect(it->first, out);
        collect(it->second, out);
      } else {
        collect(*it, out);
      }
    }
  }
}

}  // namespace

double scalar_number(const YAML::Node& node) { return numeric_value(node.Scalar()); }

nlohmann::json json_from_yaml(const YAML::Node& node) {
  switch (ytype(node)) {
    case YType::null:
      return nullptr;
    case YType::boolean:
      return bool_value(node.Scalar());
    case YType::integer: {
      double v = scalar_number(node);
      if (std::fabs(v) < 9e15) return static_cast<long long>(v);
      return v;
    }
    case YType::number: {
      double v = scalar_number(node);
      // JSON cannot hold inf/nan: keep the text so a stage's range check reports it.
      if (!std::isfinite(v)) return node.Scalar();
      return v;
    }
    case YType::string:
      return node.Scalar();
    case YType::sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& e : node) a.push_back(json_from_yaml(e));
      return a;
    }
    case YType::mapping: {
      nlohmann::json o = nlohmann::json::object();
      for (auto it = node.begin(); it != node.end(); ++it)
        o[it->first.Scalar()] = json_from_yaml(it->second);
      return o;
    }
  }
  return nullptr;
}

YType ytype(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return YType::null;
  if (node.IsSequence()) return YType::sequence;
  if (node.IsMap()) return YType::mapping;
  const std::string& s = node.Scalar();
  const std::string& tag = node.Tag();
  if (tag == "tag:yaml.org,2002:int") return YType::integer;
  if (tag == "tag:yaml.org,2002:float") return YType::number;
  if (tag == "tag:yaml.org,2002:bool") return YType::boolean;
  if (!plain(node)) return YType::string;
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return YType::null;
  if (is_bool_word(s)) return YType::boolean;
  if (core_int(s)) return YType::integer;
  if (core_float(s)) return YType::number;
  return YType::string;
}

std::string describe(const YAML::Node& node) {
  switch (ytype(node)) {
    case YType::null:
      return "nothing";
    case YType::sequence:
      return "a list";
    case YType::mapping:
      return "a mapping";
    default:
      return "'" + node.Scalar() + "'";
  }
}

std::string field_key(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string field_index(const std::string& parent, std::size_t index) {
  return fmt::format("{}[{}]", parent, index);
}

std::optional<std::string> tree_problem(const YAML::Node& root, Loc& where) {
  // An explicit stack: the walk itself must not recurse on the input.
  std::vector<std::pair<YAML::Node, std::size_t>> stack{{root, 1}};
  std::size_t nodes = 0;
  auto at = [&](const YAML::Node& n) {
    if (!n.Mark().is_null()) {
      where.line = n.Mark().line + 1;
      where.col = n.Mark().column + 1;
    }
  };
  while (!stack.empty()) {
    auto [node, depth] = stack.back();
    stack.pop_back();
    if (++nodes > kMaxYamlNodes) {
      at(node);
      return fmt::format("more than {} values in one manifest (the limit)", kMaxYamlNodes);
    }
    if (depth > kMaxYamlDepth) {
      at(node);
      return fmt::format("nested more than {} levels deep (the limit)", kMaxYamlDepth);
    }
    if (!node.IsSequence() && !node.IsMap()) continue;
    if (node.size() > kMaxYamlEntries) {
      at(node);
      return fmt::format("a {} of {} entries, more than the limit of {}",
                         node.IsMap() ? "mapping" : "list", node.size(), kMaxYamlEntries);
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (node.IsMap()) {
        stack.emplace_back(it->first, depth + 1);
        stack.emplace_back(it->second, depth + 1);
      } else {
        stack.emplace_back(*it, depth + 1);
      }
    }
  }
  return std::nullopt;
}

std::optional<YAML::Node> load_yaml_file(const std::filesystem::path& path, Problems& problems) {
  std::string text;
  try {
    io::require_input_file(path, "a YAML manifest", io::kMaxManifestBytes);
    text = read_file_text(path);
  } catch (const std::exception& e) {
    problems.add({path.string(), 0, 0}, fmt::format("cannot read the manifest: {}", e.what()));
    return std::nullopt;
  }
  return parse_yaml_text(text, path.string(), problems);
}

std::optional<YAML::Node> parse_yaml_text(const std::string& text, const std::string& source,
                                          Problems& problems) {
  try {
    YAML::Node root = YAML::Load(text);
    Loc where{source, 1, 1};
    if (auto why = tree_problem(root, where)) {
      problems.add(where, *why);
      return std::nullopt;
    }
    return root;
  } catch (const YAML::DeepRecursion& e) {
    Loc loc{source, e.mark.is_null() ? 0 : e.mark.line + 1,
            e.mark.is_null() ? 0 : e.mark.column + 1};
    problems.add(loc, fmt::format("nested more than {} levels deep (the limit)", kMaxYamlDepth));
    return std::nullopt;
  } catch (const YAML::Exception& e) {
    Loc loc{source, e.mark.is_null() ? 0 : e.mark.line + 1,
            e.mark.is_null() ? 0 : e.mark.column + 1};
    problems.add(loc, fmt::format("YAML syntax error: {}", e.msg));
    return std::nullopt;
  }
}

Reader::Reader(std::string file, std::filesystem::path folder, Problems& problems)
    : file_(std::move(file)), folder_(std::move(folder)), problems_(problems) {}

void Reader::mark_override(const YAML::Node& node, const std::string& text) {
  std::vector<YAML::Node> all;
  collect(node, all);
  for (const auto& n : all) overrides_.emplace_back(n, text);
}

Loc Reader::loc(const YAML::Node& node) const {
  // A key looked up but absent is an invalid node, whose is() and Mark() throw: no line.
  if (!node.IsDefined()) return Loc{file_, 0, 0};
  for (const auto& [n, text] : overrides_)
    if (n.is(node)) return Loc{"--set " + text, 0, 0};
  YAML::Mark m = node.Mark();
  if (m.is_null()) return Loc{file_, 0, 0};
  return Loc{file_, m.line + 1, m.column + 1};
}

void Reader::problem(const YAML::Node& node, const std::string& field, const std::string& message) {
  problem(loc(node), field, message);
}

void Reader::problem(const Loc& where, const std::string& field, const std::string& message) {
  problems_.add(where, field.empty() ? message : field + ": " + message);
}

bool Reader::mapping(const YAML::Node& node, const std::string& field, const std::string& what) {
  if (node.IsMap()) return true;
  problem(node, field, fmt::format("expected a mapping ({}), found {}", what, describe(node)));
  return false;
}

bool Reader::sequence(const YAML::Node& node, const std::string& field, const std::string& what,
                      std::size_t min_items) {
  if (!node.IsSequence()) {
    problem(node, field, fmt::format("expected a list ({}), found {}", what, describe(node)));
    return false;
  }
  if (node.size() < min_items) {
    problem(node, field,
            fmt::format("expected a list of at least {} ({}), found {} entries", min_items, what,
                        node.size()));
    return false;
  }
  return true;
}

void Reader::keys(const YAML::Node& map, const std::string& field,
                  const std::vector<std::string>& allowed,
                  const std::vector<std::string>& required) {
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) {
      problem(key, field, fmt::format("expected a key name, found {}", describe(key)));
      continue;
    }
    const std::string& name = key.Scalar();
    if (!seen.insert(name).second) {
      problem(key, field, fmt::format("key '{}' is given twice", name));
      continue;
    }
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string hint = did_you_mean(name, allowed);
      if (hint.empty()) hint = " (expected one of " + join(allowed, ", ") + ")";
      problem(key, field, fmt::format("unknown key '{}'{}", name, hint));
    }
  }
  for (const auto& r : required) {
    if (!seen.count(r)) problem(map, field, fmt::format("missing required key '{}'", r));
  }
}

std::optional<Located<std::string>> Reader::string(const YAML::Node& node, const std::string& field,
                                                   bool non_empty) {
  if (ytype(node) != YType::string) {
    problem(node, field, fmt::format("expected a string, found {}", describe(node)));
    return std::nullopt;
  }
  if (non_empty && node.Scalar().empty()) {
    problem(node, field, "expected a non-empty string, found ''");
    return std::nullopt;
  }
  return Located<std::string>{node.Scalar(), loc(node)};
}

std::optional<Located<std::string>> Reader::identifier(const YAML::Node& node,
                                                       const std::string& field) {
  auto s = string(node, field);
  if (!s) return s;
  auto id_char = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '.' || c == '-';
  };
  if (!std::all_of(s->value.begin(), s->value.end(), id_char)) {
    problem(node, field,
            fmt::format("expected an identifier (letters, digits, '_', '.', '-'), found '{}'",
                        s->value));
    return std::nullopt;
  }
  return s;
}

std::optional<Located<double>> Reader::number(const YAML::Node& node, const std::string& field,
                                              double lo, double hi, bool lo_exclusive,
                                              bool hi_exclusive) {
  YType t = ytype(node);
  if (t != YType::integer && t != YType::number) {
    problem(node, field,
            fmt::format("expected a number in {}, found {}",
                        range_text(lo, hi, lo_exclusive, hi_exclusive), describe(node)));
    return std::nullopt;
  }
  double v = numeric_value(node.Scalar());
  bool ok =
      std::isfinite(v) && (lo_exclusive ? v > lo : v >= lo) && (hi_exclusive ? v < hi : v <= hi);
  if (!ok) {
    problem(node, field,
            fmt::format("expected a {}number in {}, found {}{}", std::isfinite(v) ? "" : "finite ",
                        range_text(lo, hi, lo_exclusive, hi_exclusive), node.Scalar(),
                        std::isfinite(v) ? "" : " (.inf and .nan are not allowed here)"));
    return std::nullopt;
  }
  return Located<double>{v, loc(node)};
}

std::optional<Located<long long>> Reader::integer(const YAML::Node& node, const std::string& field,
                                                  long long lo, long long hi) {
  YType t = ytype(node);
  double v = (t == YType::integer || t == YType::number) ? numeric_value(node.Scalar()) : 0.0;
  bool integral =
      (t == YType::integer || t == YType::number) && std::isfinite(v) && std::floor(v) == v;
  if (!integral) {
    problem(node, field,
            fmt::format("expected an integer in [{}, {}], found {}", lo, hi, describe(node)));
    return std::nullopt;
  }
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    problem(node, field,
            fmt::format("expected an integer in [{}, {}], found {}", lo, hi, node.Scalar()));
    return std::nullopt;
  }
  return Located<long long>{static_cast<long long>(v), loc(node)};
}

std::optional<Located<bool>> Reader::boolean(const YAML::Node& node, const std::string& field) {
  if (ytype(node) != YType::boolean) {
    problem(node, field, fmt::format("expected true or false, found {}", describe(node)));
    return std::nullopt;
  }
  return Located<bool>{bool_value(node.Scalar()), loc(node)};
}

std::optional<Located<std::size_t>> Reader::choice(const YAML::Node& node, const std::string& field,
                                                   const std::vector<std::string>& names) {
  if (ytype(node) == YType::string) {
    auto it = std::find(names.begin(), names.end(), node.Scalar());
    if (it != names.end())
      return Located<std::size_t>{static_cast<std::size_t>(it - names.begin()), loc(node)};
  }
  std::string hint = ytype(node) == YType::string ? did_you_mean(node.Scalar(), names) : "";
  problem(node, field,
          fmt::format("expected one of {}, found {}{}", join(names, ", "), describe(node), hint));
  return std::nullopt;
}

std::optional<Located<std::filesystem::path>> Reader::path(const YAML::Node& node,
                                                           const std::string& field) {
  if (ytype(node) != YType::string || node.Scalar().empty()) {
    problem(node, field, fmt::format("expected a file path, found {}", describe(node)));
    return std::nullopt;
  }
  std::filesystem::path p(node.Scalar());
  if (p.is_relative()) p = folder_ / p;
  return Located<std::filesystem::path>{p.lexically_normal(), loc(node)};
}

}  // namespace relight::manifest::detail
