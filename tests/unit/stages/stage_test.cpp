// The stage-kind declarations (stages/stage.h): the generated table, lookups, and that every
// schema `$defs/<kind>_params` key is a declared user param of that kind and vice versa, with
// the same default, range and choices.
#include "stages/stage.h"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "base/files.h"
#include "stages/params.h"

using namespace relight;
using namespace relight::stages;
using nlohmann::json;

namespace {

std::set<std::string> split(std::string_view s) {
  std::set<std::string> out;
  while (!s.empty()) {
    const auto bar = s.find('|');
    out.emplace(s.substr(0, bar));
    if (bar == std::string_view::npos) break;
    s.remove_prefix(bar + 1);
  }
  return out;
}

json schema() {
  return json::parse(
      read_file_text(std::string(RELIGHT_SOURCE_DIR) + "/schemas/pipeline.schema.json"));
}

/// The branch of a property that carries its type (the number branch of a oneOf such as
/// a number or "auto").
const json& typed(const json& prop) {
  if (prop.contains("type") || !prop.contains("oneOf")) return prop;
  for (const json& b : prop["oneOf"])
    if (b.contains("type")) return b;
  return prop;
}

ParamType schema_type(const json& prop) {
  const std::string t = prop.at("type").get<std::string>();
  if (t == "number") return ParamType::number;
  if (t == "integer") return ParamType::integer;
  if (t == "boolean") return ParamType::boolean;
  if (t == "array") return ParamType::array;
  if (t == "object") return ParamType::object;
  return prop.contains("enum") ? ParamType::choice : ParamType::text;
}

constexpr double kNoLow = ParamDecl{}.lo;
constexpr double kNoHigh = ParamDecl{}.hi;

}  // namespace

TEST_CASE("the kind table: sorted, unique, and every kind found by its name") {
  const auto kinds = stage_kinds();
  REQUIRE(kinds.size() >= 18);
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    INFO(std::string(kinds[k]->name));
    CHECK(find_stage_kind(kinds[k]->name) == kinds[k]);
    CHECK((kinds[k]->run != nullptr));
    CHECK(kinds[k]->version >= 1);
    if (k > 0) CHECK((kinds[k - 1]->name < kinds[k]->name));
  }
  CHECK(find_stage_kind("hdr_merge") != nullptr);
  CHECK(find_stage_kind("exposure_scale") == nullptr);  // never planned: not declared
  CHECK(find_stage_kind("hdr_merg") == nullptr);
  CHECK(find_stage_kind("") == nullptr);
}

TEST_CASE("slot, output and param lookups") {
  const StageKind& k = *find_stage_kind("hdr_merge");
  REQUIRE(k.slot("brackets") != nullptr);
  CHECK((k.slot("brackets")->arity == Arity::many));
  CHECK((k.slot("valid_mask")->arity == Arity::optional));
  CHECK(k.slot("bracket") == nullptr);
  REQUIRE(k.output("radiance") != nullptr);
  CHECK(std::string(k.output("radiance")->file) == "radiance.exr");
  CHECK((k.output("radiance")->type == ArtifactType::image));
  CHECK(k.output("radiance.exr") == nullptr);  // outputs are named, not found by file
  REQUIRE(k.param("saturation") != nullptr);
  CHECK(k.param("saturation")->user);
  CHECK_FALSE(k.param("exposures")->user);
  CHECK(k.param("high") == nullptr);
  // Indexed outputs: a family of files.
  const OutputDecl* scaled = find_stage_kind("colour_scale")->output("scaled");
  REQUIRE(scaled != nullptr);
  CHECK(scaled->indexed);
  CHECK(scaled->file_of(1) == "scaled_1.exr");
  CHECK(find_stage_kind("simulate")->output("images")->file_of(7) == "sim_0007.exr");
  CHECK(k.output("radiance")->file_of(3) == "radiance.exr");
}

TEST_CASE("every declaration is self-consistent: names unique, defaults valid") {
  for (const StageKind* k : stage_kinds()) {
    INFO(std::string(k->name));
    std::set<std::string> slots, outputs, files, params;
    for (const SlotDecl& s : k->inputs) CHECK(slots.emplace(s.name).second);
    for (const OutputDecl& o : k->outputs) {
      CHECK(outputs.emplace(o.name).second);
      CHECK(files.emplace(o.file).second);
      // Folders (a trailing '/') are the artifacts made of several files: frame sets and the
      // background table; every other output is one file.
      const bool folder = o.type == ArtifactType::frames || o.type == ArtifactType::background_table;
      CHECK((o.file.find('/') == (folder ? o.file.size() - 1 : std::string_view::npos)));
      CHECK(o.indexed == (o.file.find('{') != std::string_view::npos));
    }
    CHECK_FALSE(k->outputs.empty());
    for (const ParamDecl& p : k->params) {
      INFO(std::string(p.name));
      CHECK(params.emplace(p.name).second);
      CHECK_FALSE(p.doc.empty());
      CHECK((!p.planner || p.user));  // a planner-only key is a key of the schema
      CHECK(p.lo <= p.hi);
      CHECK((p.type == ParamType::choice) == !p.choices.empty());
      const json d = param_default(p);
      if (d.is_null()) continue;
      switch (p.type) {
        case ParamType::number:
        case ParamType::integer: {
          REQUIRE(d.is_number());
          CHECK((p.type == ParamType::number || d.is_number_integer()));
          const double v = d.get<double>();
          CHECK((p.lo_open ? v > p.lo : v >= p.lo));
          CHECK((p.hi_open ? v < p.hi : v <= p.hi));
          break;
        }
        case ParamType::boolean:
          CHECK(d.is_boolean());
          break;
        case ParamType::text:
          CHECK(d.is_string());
          break;
        case ParamType::choice:
          REQUIRE(d.is_string());
          CHECK(split(p.choices).count(d.get<std::string>()) == 1);
          break;
        case ParamType::array:
          CHECK(d.is_array());
          break;
        case ParamType::object:
          CHECK(d.is_object());
          break;
      }
    }
  }
}

TEST_CASE("the schema's stage params are the kinds' declared user params, and vice versa") {
  const json s = schema();
  const json& defs = s.at("$defs");
  const json& sections = s.at("properties").at("stages").at("properties");
  std::set<std::string> schema_kinds;
  for (const auto& [def, body] : defs.items()) {
    if (def.size() < 7 || def.substr(def.size() - 7) != "_params") continue;
    const std::string kind = def.substr(0, def.size() - 7);
    schema_kinds.insert(kind);
    INFO("kind ", kind);
    const StageKind* k = find_stage_kind(kind);
    REQUIRE_MESSAGE(k != nullptr, "$defs/", def, " names no declared stage kind");
    CHECK(sections.contains(kind));
    const json props = body.value("properties", json::object());
    std::set<std::string> in_schema, declared;
    for (const auto& [name, prop] : props.items()) in_schema.insert(name);
    for (const ParamDecl& p : k->params)
      if (p.user) declared.insert(std::string(p.name));
    CHECK(in_schema == declared);
    for (const auto& [name, prop_any] : props.items()) {
      const ParamDecl* p = k->param(name);
      if (p == nullptr) continue;
      INFO("param ", name);
      const json& prop = typed(prop_any);
      CHECK((schema_type(prop) == p->type));
      CHECK(prop_any.value("default", json()) == param_default(*p));
      if (p->type == ParamType::choice) {
        std::set<std::string> e;
        for (const json& v : prop.at("enum")) e.insert(v.get<std::string>());
        CHECK(e == split(p->choices));
      }
      const bool lo_open = prop.contains("exclusiveMinimum");
      const bool hi_open = prop.contains("exclusiveMaximum");
      const json lo = prop.value(lo_open ? "exclusiveMinimum" : "minimum", json());
      const json hi = prop.value(hi_open ? "exclusiveMaximum" : "maximum", json());
      if (p->type == ParamType::number || p->type == ParamType::integer) {
        CHECK(lo_open == p->lo_open);
        CHECK(hi_open == p->hi_open);
        CHECK((lo.is_null() ? kNoLow : lo.get<double>()) == p->lo);
        CHECK((hi.is_null() ? kNoHigh : hi.get<double>()) == p->hi);
      } else {
        CHECK(lo.is_null());
        CHECK(hi.is_null());
      }
    }
  }
  // Every kind with user params has its schema section.
  for (const StageKind* k : stage_kinds()) {
    const bool has_user =
        std::any_of(k->params.begin(), k->params.end(), [](const ParamDecl& p) { return p.user; });
    if (has_user)
      CHECK_MESSAGE(schema_kinds.count(std::string(k->name)) == 1, std::string(k->name));
  }
  for (const auto& [kind, section] : sections.items())
    CHECK_MESSAGE(schema_kinds.count(kind), kind);
}
