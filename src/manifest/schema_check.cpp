// A small JSON Schema (draft 2020-12) checker for YAML trees: only the keywords the project's
// schemas use, with messages in the manifest style (field path, expected, found).
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>

#include "base/files.h"
#include "base/strings.h"
#include "manifest/decode.h"
#include "manifest/pattern.h"

namespace relight::manifest::detail {
namespace {

const std::set<std::string>& known_keywords() {
  static const std::set<std::string> k = {"$ref",
                                          "type",
                                          "enum",
                                          "const",
                                          "minimum",
                                          "maximum",
                                          "exclusiveMinimum",
                                          "exclusiveMaximum",
                                          "minLength",
                                          "pattern",
                                          "minItems",
                                          "maxItems",
                                          "items",
                                          "prefixItems",
                                          "properties",
                                          "required",
                                          "additionalProperties",
                                          "minProperties",
                                          "oneOf",
                                          "anyOf",
                                          "allOf",
                                          "not",
                                          "title",
                                          "description",
                                          "$schema",
                                          "$id",
                                          "$defs",
                                          "default"};
  return k;
}

const nlohmann::json& resolve(const nlohmann::json& root, const std::string& ref) {
  if (ref.rfind("#/", 0) != 0) throw std::logic_error("schema: unsupported $ref " + ref);
  return root.at(nlohmann::json::json_pointer(ref.substr(1)));
}

bool type_matches(YType t, const std::string& name, const YAML::Node& node) {
  if (name == "object") return t == YType::mapping;
  if (name == "array") return t == YType::sequence;
  if (name == "string") return t == YType::string;
  if (name == "boolean") return t == YType::boolean;
  if (name == "null") return t == YType::null;
  if (name == "integer") {
    if (t == YType::integer) return true;
    if (t != YType::number) return false;
    double v = scalar_number(node);
    return std::isfinite(v) && std::floor(v) == v;
  }
  if (name == "number") return t == YType::integer || t == YType::number;
  throw std::logic_error("schema: unknown type " + name);
}

std::string type_phrase(const std::string& name) {
  if (name == "object") return "a mapping";
  if (name == "array") return "a list";
  if (name == "string") return "a string";
  if (name == "boolean") return "true or false";
  if (name == "null") return "nothing";
  if (name == "integer") return "an integer";
  return "a number";
}

bool json_equals_yaml(const nlohmann::json& value, const YAML::Node& node) {
  return json_from_yaml(node) == value;
}

std::string json_text(const nlohmann::json& v) {
  return v.is_string() ? "'" + v.get<std::string>() + "'" : v.dump();
}

}  // namespace

bool check_against_schema(Reader& r, const YAML::Node& node, const nlohmann::json& schema,
                          const nlohmann::json& root, const std::string& field, bool report) {
  if (schema.is_boolean()) {
    if (!schema.get<bool>() && report) r.problem(node, field, "not allowed here");
    return schema.get<bool>();
  }
  for (const auto& [key, value] : schema.items()) {
    if (!known_keywords().count(key))
      throw std::logic_error("schema keyword '" + key + "' is not supported by the C++ checker");
  }
  auto fail_with = [&](const std::string& message) {
    if (report) r.problem(node, field, message);
    return false;
  };
  if (schema.contains("$ref")) {
    if (!check_against_schema(r, node, resolve(root, schema["$ref"]), root, field, report))
      return false;
  }
  YType t = ytype(node);
  if (schema.contains("type")) {
    std::vector<std::string> names;
    if (schema["type"].is_string())
      names.push_back(schema["type"]);
    else
      for (const auto& n : schema["type"]) names.push_back(n);
    bool ok = false;
    for (const auto& n : names) ok = ok || type_matches(t, n, node);
    if (!ok) {
      std::vector<std::string> phrases;
      for (const auto& n : names)
        if (n != "null") phrases.push_back(type_phrase(n));
      return fail_with(fmt::format("expected {}, found {}", join(phrases, " or "), describe(node)));
    }
  }
  if (schema.contains("const") && !json_equals_yaml(schema["const"], node))
    return fail_with(
        fmt::format("expected {}, found {}", json_text(schema["const"]), describe(node)));
  if (schema.contains("enum")) {
    bool ok = false;
    std::vector<std::string> names;
    for (const auto& e : schema["enum"]) {
      ok = ok || json_equals_yaml(e, node);
      names.push_back(e.is_string() ? e.get<std::string>() : e.dump());
    }
    if (!ok) {
      std::string hint = t == YType::string ? did_you_mean(node.Scalar(), names) : "";
      return fail_with(
          fmt::format("expected one of {}, found {}{}", join(names, ", "), describe(node), hint));
    }
  }
  if (t == YType::integer || t == YType::number) {
    double v = scalar_number(node);
    bool has_range = schema.contains("minimum") || schema.contains("maximum") ||
                     schema.contains("exclusiveMinimum") || schema.contains("exclusiveMaximum");
    if (has_range) {
      bool ok = std::isfinite(v);
      std::string lo = "-inf", hi = "inf", lb = "(", rb = ")";
      if (schema.contains("minimum")) {
        double m = schema["minimum"];
        ok = ok && v >= m;
        lo = fmt::format("{}", m);
        lb = "[";
      }
      if (schema.contains("exclusiveMinimum")) {
        double m = schema["exclusiveMinimum"];
        ok = ok && v > m;
        lo = fmt::format("{}", m);
      }
      if (schema.contains("maximum")) {
        double m = schema["maximum"];
        ok = ok && v <= m;
        hi = fmt::format("{}", m);
        rb = "]";
      }
      if (schema.contains("exclusiveMaximum")) {
        double m = schema["exclusiveMaximum"];
        ok = ok && v < m;
        hi = fmt::format("{}", m);
      }
      if (!ok)
        return fail_with(fmt::format(
            "expected a number in {}{}, {}{}, found {}{}", lb, lo, hi, rb, node.Scalar(),
            std::isfinite(v) ? "" : " (.inf and .nan are not allowed here)"));
    }
  }
  if (t == YType::string) {
    const std::string& s = node.Scalar();
    if (schema.contains("minLength") && s.size() < schema["minLength"].get<std::size_t>())
      return fail_with(fmt::format("expected a string of at least {} characters, found '{}'",
                                   schema["minLength"].get<std::size_t>(), s));
    if (schema.contains("pattern") &&
        !cached_pattern(schema["pattern"].get<std::string>()).search(s))
      return fail_with(fmt::format("expected a string matching {}, found '{}'",
                                   schema["pattern"].get<std::string>(), s));
  }
  if (t == YType::sequence) {
    std::size_t n = node.size();
    if (schema.contains("minItems") && n < schema["minItems"].get<std::size_t>())
      return fail_with(fmt::format("expected at least {} entries, found {}",
                                   schema["minItems"].get<std::size_t>(), n));
    if (schema.contains("maxItems") && n > schema["maxItems"].get<std::size_t>())
      return fail_with(fmt::format("expected at most {} entries, found {}",
                                   schema["maxItems"].get<std::size_t>(), n));
    std::size_t prefix = 0;
    bool ok = true;
    if (schema.contains("prefixItems")) {
      const auto& items = schema["prefixItems"];
      prefix = items.size();
      for (std::size_t i = 0; i < n && i < prefix; ++i)
        ok = check_against_schema(r, node[i], items[i], root, field_index(field, i), report) && ok;
    }
    if (schema.contains("items")) {
      for (std::size_t i = prefix; i < n; ++i)
        ok = check_against_schema(r, node[i], schema["items"], root, field_index(field, i),
                                  report) &&
             ok;
    }
    if (!ok) return false;
  }
  if (t == YType::mapping) {
    bool ok = true;
    std::vector<std::string> known;
    if (schema.contains("properties"))
      for (const auto& [k, v] : schema["properties"].items()) known.push_back(k);
    if (schema.contains("minProperties") &&
        node.size() < schema["minProperties"].get<std::size_t>())
      return fail_with(fmt::format("expected at least {} keys, found {}",
                                   schema["minProperties"].get<std::size_t>(), node.size()));
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      std::string key = it->first.IsScalar() ? it->first.Scalar() : "";
      if (!seen.insert(key).second) {
        if (report) r.problem(it->first, field, fmt::format("key '{}' is given twice", key));
        ok = false;
        continue;
      }
      std::string sub = field_key(field, key);
      if (schema.contains("properties") && schema["properties"].contains(key)) {
        ok =
            check_against_schema(r, it->second, schema["properties"][key], root, sub, report) && ok;
      } else if (schema.contains("additionalProperties")) {
        const auto& extra = schema["additionalProperties"];
        if (extra.is_boolean() && !extra.get<bool>()) {
          if (report) {
            std::string hint = did_you_mean(key, known);
            if (hint.empty() && !known.empty())
              hint = " (expected one of " + join(known, ", ") + ")";
            if (known.empty()) hint = " (this takes no keys)";
            r.problem(it->first, field, fmt::format("unknown key '{}'{}", key, hint));
          }
          ok = false;
        } else {
          ok = check_against_schema(r, it->second, extra, root, sub, report) && ok;
        }
      }
    }
    if (schema.contains("required")) {
      for (const auto& req : schema["required"]) {
        if (!seen.count(req.get<std::string>())) {
          if (report)
            r.problem(node, field,
                      fmt::format("missing required key '{}'", req.get<std::string>()));
          ok = false;
        }
      }
    }
    if (!ok) return false;
  }
  if (schema.contains("allOf")) {
    bool ok = true;
    for (const auto& s : schema["allOf"])
      ok = check_against_schema(r, node, s, root, field, report) && ok;
    if (!ok) return false;
  }
  std::string expected = schema.contains("description") ? schema["description"].get<std::string>()
                                                        : std::string("a valid value");
  if (!expected.empty() && expected.back() == '.') expected.pop_back();
  if (!expected.empty() && expected[0] >= 'A' && expected[0] <= 'Z' &&
      !(expected.size() > 1 && expected[1] >= 'A' && expected[1] <= 'Z'))
    expected[0] = static_cast<char>(expected[0] - 'A' + 'a');
  if (schema.contains("anyOf")) {
    bool ok = false;
    for (const auto& s : schema["anyOf"])
      ok = ok || check_against_schema(r, node, s, root, field, false);
    if (!ok) return fail_with(fmt::format("expected {}, found {}", expected, describe(node)));
  }
  if (schema.contains("oneOf")) {
    int matches = 0;
    for (const auto& s : schema["oneOf"])
      matches += check_against_schema(r, node, s, root, field, false) ? 1 : 0;
    if (matches != 1)
      return fail_with(fmt::format("expected {}, found {}", expected, describe(node)));
  }
  if (schema.contains("not") && check_against_schema(r, node, schema["not"], root, field, false))
    return fail_with(fmt::format("expected {}, found {}", expected, describe(node)));
  return true;
}

nlohmann::json load_schema(const std::string& name) {
  std::filesystem::path dir;
  if (const char* env = std::getenv("RELIGHT_SCHEMA_DIR"); env && *env) {
    dir = env;
  } else {
#ifdef RELIGHT_SCHEMA_DIR
    dir = RELIGHT_SCHEMA_DIR;
#else
    dir = "schemas";
#endif
  }
  std::filesystem::path path = dir / name;
  std::string text;
  try {
    text = read_file_text(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(
        fmt::format("cannot read the schema {} (set RELIGHT_SCHEMA_DIR to the folder of the "
                    "project's schemas): {}",
                    path.string(), e.what()));
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
}

}  // namespace relight::manifest::detail
