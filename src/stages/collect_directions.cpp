#include "stages/collect_directions.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/near_geometry_json.h"
#include "base/error.h"
#include "base/files.h"
#include "math/near_light.h"
#include "stages/params.h"
#include "stages/voronoi.h"

namespace relight::stages {

using artifacts::LightRecord;
using artifacts::LightSet;
using artifacts::read_light_record;
using artifacts::write_light_set;
namespace {
constexpr SlotDecl kCollectDirectionsInputs[] = {
    {"lights", Arity::many, ArtifactType::light},
};
constexpr OutputDecl kCollectDirectionsOutputs[] = {
    {"directions", "directions.json", ArtifactType::directions},
    {"highlights", "highlights.json", ArtifactType::table},
};
constexpr ParamDecl kCollectDirectionsParams[] = {
    {.name = "near",
     .type = ParamType::object,
     .doc = "Near lights (planner): {positions: [[x, y, z], ...] in light order, geometry "
            "(artifacts/near_geometry_json.h), reference: the reference condition's index}."},
};
}  // namespace

RELIGHT_STAGE_KIND(collect_directions) = {"collect_directions",     2,
                                          kCollectDirectionsInputs, kCollectDirectionsOutputs,
                                          kCollectDirectionsParams, run_collect_directions};

namespace {
/// Near lights (every condition's light given by position): the light set's near block, its
/// directions those from the reference point, its intensities the torch's inverse-square
/// falloff relative to the reference condition's, (r_ref / r_i)^2 at the reference point.
void make_near(const nlohmann::json& n, LightSet& set, nlohmann::json& table) {
  const std::string what = "collect_directions: near";
  if (!n.is_object() || !n.contains("positions") || !n["positions"].is_array() ||
      !n.contains("geometry") || !n.contains("reference") || !n["reference"].is_number_integer() ||
      n["reference"].get<long long>() < 0)
    fail("{} must hold 'positions', 'geometry' and 'reference'", what);
  math::NearLights near;
  for (const auto& q : n["positions"]) {
    if (!q.is_array() || q.size() != 3 || !q[0].is_number() || !q[1].is_number() ||
        !q[2].is_number())
      fail("{}.positions: expected [x, y, z], found {}", what, q.dump());
    near.positions.push_back({q[0].get<double>(), q[1].get<double>(), q[2].get<double>()});
  }
  if (near.positions.size() != set.directions.size())
    fail("{}: {} positions for {} lights", what, near.positions.size(), set.directions.size());
  const auto ref = static_cast<std::size_t>(n["reference"].get<long long>());
  if (ref >= near.positions.size()) fail("{}.reference: no light {}", what, ref);
  near.geometry = artifacts::near_geometry_from_json(n["geometry"], what, "geometry");
  const std::string why = math::near_reference(near);
  if (!why.empty()) fail("{}: {}", what, why);
  set.directions = near.reference_directions;
  for (std::size_t i = 0; i < near.positions.size(); ++i) {
    const double q = near.reference_distances[ref] / near.reference_distances[i];
    set.intensities[i] = {q * q, q * q, q * q};
    const math::Vec3& x = near.positions[i];
    table[i]["source"] = "manual position";
    table[i]["position"] = {x.x, x.y, x.z};
    table[i]["direction"] = {set.directions[i].x, set.directions[i].y, set.directions[i].z};
    table[i]["intensity"] = q * q;
  }
  set.near = std::move(near);
}
}  // namespace

void run_collect_directions(const StageIO& io) {
  ParamReader p(relight_stage_kind_collect_directions, io.params);
  const nlohmann::json near = p.has("near") ? p.raw("near") : nlohmann::json();
  p.finish();
  const auto& files = io.input_list("lights");
  if (files.empty()) fail("collect_directions: no light.json inputs");
  LightSet set;
  nlohmann::json table = nlohmann::json::array();
  nlohmann::json skipped = nlohmann::json::array();
  std::map<std::string, std::vector<std::string>> cameras;  // fov description -> conditions
  bool any_guess = false;
  int manual = 0, used = 0;
  double conf_sum = 0.0, conf_min = 2.0;
  std::string least;
  for (const auto& f : files) {
    LightRecord light = read_light_record(f);
    const std::string cond = light.condition;
    const bool skip = light.json.value("skipped", false);
    set.directions.push_back(light.direction);
    set.intensities.push_back({1.0, 1.0, 1.0});
    set.skipped.push_back(skip);
    if (light.json.contains("camera") && light.json["camera"].is_object()) {
      const auto& cam = light.json["camera"];
      const auto& fov = cam.contains("fov_deg") ? cam["fov_deg"] : nlohmann::json();
      const std::string source = cam.value("fov_source", "?");
      cameras[fov.is_number() ? fmt::format("{:.2f} deg ({})", fov.get<double>(), source)
                              : source]
          .push_back(cond);
      any_guess = any_guess || cam.value("guessed", false);
    }
    if (skip) {
      skipped.push_back({{"condition", cond},
                         {"image", light.json.value("image", "")},
                         {"reason", light.json.value("skip_reason", "")}});
    } else {
      ++used;
      const double c = light.confidence;
      if (light.source != "detected") ++manual;
      conf_sum += c;
      if (c < conf_min) {
        conf_min = c;
        least = cond;
      }
    }
    table.push_back(std::move(light.json));
  }
  if (used == 0)
    fail(
        "collect_directions: every picture was skipped (on_uncertain: skip), first '{}': {}; "
        "give some lights by hand or check the mirror ball",
        skipped[0]["condition"].get<std::string>(), skipped[0]["reason"].get<std::string>());
  if (!near.is_null()) make_near(near, set, table);
  // Pictures whose lights show one direction: kept, their cell shared (merged, voronoi.h).
  nlohmann::json merged = nlohmann::json::array();
  for (const auto& g : stages::same_direction_groups(set)) {
    std::vector<std::string> ids;
    for (std::size_t i : g) ids.push_back(table[i]["condition"].get<std::string>());
    const math::Vec3 v = set.directions[g.front()];
    const std::string text = fmt::format(
        "conditions '{}' show the same light direction [{:.6f}, {:.6f}, {:.6f}] (a repeated "
        "picture, or one ball pixel): merged, each picture weighted 1/{} of the light's cell "
        "(the relit image uses their mean)",
        fmt::join(ids, "', '"), v.x, v.y, v.z, g.size());
    std::fprintf(stderr, "warning: collect_directions: %s\n", text.c_str());
    merged.push_back({{"conditions", ids}, {"direction", {v.x, v.y, v.z}}, {"warning", text}});
  }
  for (const auto& s : skipped)
    std::fprintf(stderr, "warning: collect_directions: condition '%s' skipped (weight 0): %s\n",
                 s["condition"].get<std::string>().c_str(),
                 s["reason"].get<std::string>().c_str());
  nlohmann::json camera = nlohmann::json::array();
  for (const auto& [fov, ids] : cameras) camera.push_back({{"fov", fov}, {"conditions", ids}});
  if (any_guess) {
    std::vector<std::string> parts;
    for (const auto& [fov, ids] : cameras) parts.push_back(fmt::format("{} for {} pictures", fov, ids.size()));
    const std::string text = fmt::format(
        "the camera's field of view is not in the manifest: {}; give camera.fov_deg (or "
        "focal_mm and sensor_mm) if that is wrong (an orthographic ball is exact only for a "
        "long lens or a ball at the picture's centre)",
        fmt::join(parts, ", "));
    std::fprintf(stderr, "warning: collect_directions: %s\n", text.c_str());
    camera.push_back({{"warning", text}});
  }
  write_light_set(io.output("directions.json"), set);
  const int n = static_cast<int>(files.size());
  nlohmann::json out = {{"lights", table},
                        {"skipped", skipped},
                        {"merged", merged},
                        {"camera", camera},
                        {"summary",
                         {{"count", n},
                          {"used", used},
                          {"skipped", static_cast<int>(skipped.size())},
                          {"merged_groups", static_cast<int>(merged.size())},
                          {"detected", used - manual},
                          {"manual", manual},
                          {"mean_confidence", conf_sum / used},
                          {"min_confidence", conf_min},
                          {"least_confident", least}}}};
  write_file_atomic(io.output("highlights.json"), out.dump(1));
}

}  // namespace relight::stages
