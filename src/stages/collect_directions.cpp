#include "stages/collect_directions.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "stages/light_directions.h"
#include "stages/params.h"

namespace relight::stages {

void run_collect_directions(const StageIO& io) {
  ParamReader p("collect_directions", io.params);
  p.finish();
  const auto& files = io.input_list("lights");
  if (files.empty()) fail("collect_directions: no light.json inputs");
  LightSet set;
  nlohmann::json table = nlohmann::json::array();
  int manual = 0;
  double conf_sum = 0.0, conf_min = 2.0;
  std::string least;
  for (const auto& f : files) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file_text(f));
    } catch (const nlohmann::json::exception& e) {
      fail("{}: not valid JSON: {}", f.string(), e.what());
    }
    const auto& d = j.contains("direction") ? j["direction"] : nlohmann::json();
    if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number() ||
        !d[2].is_number() || !j.contains("confidence") || !j["confidence"].is_number() ||
        !j.contains("condition") || !j["condition"].is_string())
      fail("{}: expected a light.json with condition, direction [x, y, z] and confidence",
           f.string());
    const math::Vec3 v{d[0].get<double>(), d[1].get<double>(), d[2].get<double>()};
    if (!(std::abs(math::length(v) - 1.0) < 1e-6))
      fail("{}: direction must be a unit vector, found length {}", f.string(), math::length(v));
    const std::string cond = j["condition"].get<std::string>();
    for (std::size_t k = 0; k < set.directions.size(); ++k) {
      if (math::dot(set.directions[k], v) > 1.0 - 1e-12)
        fail(
            "conditions '{}' and '{}' have the same light direction [{}, {}, {}]: each "
            "condition needs its own direction (check their manual lights or their pictures)",
            table[k]["condition"].get<std::string>(), cond, v.x, v.y, v.z);
    }
    set.directions.push_back(v);
    set.intensities.push_back({1.0, 1.0, 1.0});
    const double c = j["confidence"].get<double>();
    if (j.value("source", "") != "detected") ++manual;
    conf_sum += c;
    if (c < conf_min) {
      conf_min = c;
      least = cond;
    }
    table.push_back(std::move(j));
  }
  write_file_atomic(io.output("directions.json"), light_set_to_json(set).dump(1));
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

}  // namespace relight::stages
