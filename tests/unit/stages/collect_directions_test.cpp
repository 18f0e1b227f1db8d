// Stage collect_directions: the free-form pipeline's light.json files -> directions.json.
#include "stages/collect_directions.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "math/sphere.h"
#include "artifacts/directions.h"

using namespace relight;
using math::Vec3;
namespace fs = std::filesystem;

namespace {

double angle_deg(Vec3 a, Vec3 b) {
  return std::acos(std::clamp(math::dot(math::normalize(a), math::normalize(b)), -1.0, 1.0)) *
         180.0 / math::kPi;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("relight_collect_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST_CASE("collect_directions: light.json files -> directions.json, duplicate directions fail") {
  const fs::path dir = fresh_dir("collect");
  auto light = [&](const std::string& id, Vec3 d, double conf, const char* source) {
    const fs::path p = dir / (id + ".json");
    d = math::normalize(d);
    write_file_atomic(p, nlohmann::json{{"condition", id},
                                        {"source", source},
                                        {"direction", {d.x, d.y, d.z}},
                                        {"confidence", conf}}
                             .dump());
    return p;
  };
  stages::StageIO io;
  io.params = nlohmann::json::object();
  io.inputs["lights"] = {light("a", {0, 1, 0}, 0.9, "detected"),
                         light("b", {1, 0, 1}, 0.4, "detected"),
                         light("c", {0, 0, 1}, 1.0, "manual direction")};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  stages::run_collect_directions(io);
  const artifacts::LightSet set = artifacts::read_light_set(io.output("directions.json"));
  REQUIRE(set.directions.size() == 3);
  CHECK(angle_deg(set.directions[1], {1, 0, 1}) < 1e-9);
  CHECK(set.intensities[2][1] == 1.0);
  const auto t = nlohmann::json::parse(read_file_text(io.output("highlights.json")));
  CHECK(t["summary"]["count"] == 3);
  CHECK(t["summary"]["manual"] == 1);
  CHECK(t["summary"]["least_confident"] == "b");
  CHECK(t["summary"]["mean_confidence"].get<double>() == doctest::Approx(2.3 / 3));

  io.inputs["lights"].push_back(light("d", {0, 2, 0}, 0.9, "detected"));
  CHECK_THROWS_WITH_AS(stages::run_collect_directions(io),
                       doctest::Contains("conditions 'a' and 'd' have the same light direction"),
                       UserError);
}
