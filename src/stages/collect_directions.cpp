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
#include "base/error.h"
#include "base/files.h"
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
}  // namespace

RELIGHT_STAGE_KIND(collect_directions) = {"collect_directions",      2,  kCollectDirectionsInputs,
                                          kCollectDirectionsOutputs, {}, run_collect_directions};

void run_collect_directions(const StageIO& io) {
  ParamReader p(relight_stage_kind_collect_directions, io.params);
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
