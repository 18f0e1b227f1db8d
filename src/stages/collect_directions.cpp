#include "stages/collect_directions.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "artifacts/directions.h"
#include "base/error.h"
#include "base/files.h"
#include "stages/params.h"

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

RELIGHT_STAGE_KIND(collect_directions) = {"collect_directions",      1,  kCollectDirectionsInputs,
                                          kCollectDirectionsOutputs, {}, run_collect_directions};

void run_collect_directions(const StageIO& io) {
  ParamReader p(relight_stage_kind_collect_directions, io.params);
  p.finish();
  const auto& files = io.input_list("lights");
  if (files.empty()) fail("collect_directions: no light.json inputs");
  LightSet set;
  nlohmann::json table = nlohmann::json::array();
  int manual = 0;
  double conf_sum = 0.0, conf_min = 2.0;
  std::string least;
  for (const auto& f : files) {
    LightRecord light = read_light_record(f);
    const math::Vec3 v = light.direction;
    const std::string cond = light.condition;
    for (std::size_t k = 0; k < set.directions.size(); ++k) {
      if (math::dot(set.directions[k], v) > 1.0 - 1e-12)
        fail(
            "conditions '{}' and '{}' have the same light direction [{}, {}, {}]: each "
            "condition needs its own direction (check their manual lights or their pictures)",
            table[k]["condition"].get<std::string>(), cond, v.x, v.y, v.z);
    }
    set.directions.push_back(v);
    set.intensities.push_back({1.0, 1.0, 1.0});
    const double c = light.confidence;
    if (light.source != "detected") ++manual;
    conf_sum += c;
    if (c < conf_min) {
      conf_min = c;
      least = cond;
    }
    table.push_back(std::move(light.json));
  }
  write_light_set(io.output("directions.json"), set);
  const int n = static_cast<int>(files.size());
  nlohmann::json out = {{"lights", table},
                        {"summary",
                         {{"count", n},
                          {"detected", n - manual},
                          {"manual", manual},
                          {"mean_confidence", conf_sum / n},
                          {"min_confidence", conf_min},
                          {"least_confident", least}}}};
  write_file_atomic(io.output("highlights.json"), out.dump(1));
}

}  // namespace relight::stages
