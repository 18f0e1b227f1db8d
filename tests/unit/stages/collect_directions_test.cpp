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

TEST_CASE("collect_directions: light.json files -> directions.json, duplicate directions merge") {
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

  // A repeated direction (the same picture twice, or one ball pixel) no longer fails the run:
  // both lights are kept, in order, and recorded as one merged group with a warning.
  io.inputs["lights"].push_back(light("d", {0, 2, 0}, 0.9, "detected"));
  stages::run_collect_directions(io);
  const artifacts::LightSet set2 = artifacts::read_light_set(io.output("directions.json"));
  REQUIRE(set2.directions.size() == 4);
  CHECK(set2.skipped.empty());
  const auto t2 = nlohmann::json::parse(read_file_text(io.output("highlights.json")));
  REQUIRE(t2["merged"].size() == 1);
  CHECK(t2["merged"][0]["conditions"] == nlohmann::json::array({"a", "d"}));
  CHECK(t2["merged"][0]["warning"].get<std::string>().find("merged") != std::string::npos);
  CHECK(t2["summary"]["merged_groups"] == 1);
  CHECK(t2["summary"]["used"] == 4);
}

TEST_CASE("collect_directions: skipped pictures are marked in directions.json and listed") {
  const fs::path dir = fresh_dir("skipped");
  auto light = [&](const std::string& id, Vec3 d, double conf, bool skipped) {
    const fs::path p = dir / (id + ".json");
    d = math::normalize(d);
    nlohmann::json j{{"condition", id},
                     {"source", "detected"},
                     {"image", id + ".png"},
                     {"direction", {d.x, d.y, d.z}},
                     {"confidence", conf}};
    if (skipped) {
      j["skipped"] = true;
      j["skip_reason"] = "no highlight found on the mirror ball in " + id + ".png";
    }
    write_file_atomic(p, j.dump());
    return p;
  };
  stages::StageIO io;
  io.params = nlohmann::json::object();
  // The skipped light shares its (fallback) direction with 'c': not a merge, it has no cell.
  io.inputs["lights"] = {light("a", {0, 1, 0}, 0.9, false), light("b", {0, 0, 1}, 0.0, true),
                         light("c", {0, 0, 1}, 0.5, false)};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  stages::run_collect_directions(io);
  const artifacts::LightSet set = artifacts::read_light_set(io.output("directions.json"));
  REQUIRE(set.directions.size() == 3);
  CHECK_FALSE(set.is_skipped(0));
  CHECK(set.is_skipped(1));
  CHECK_FALSE(set.is_skipped(2));
  const auto t = nlohmann::json::parse(read_file_text(io.output("highlights.json")));
  REQUIRE(t["skipped"].size() == 1);
  CHECK(t["skipped"][0]["condition"] == "b");
  CHECK(t["skipped"][0]["image"] == "b.png");
  CHECK(t["skipped"][0]["reason"].get<std::string>().find("no highlight") != std::string::npos);
  CHECK(t["merged"].empty());
  CHECK(t["summary"]["skipped"] == 1);
  CHECK(t["summary"]["used"] == 2);
  CHECK(t["summary"]["least_confident"] == "c");  // over the pictures used

  // Every picture skipped: nothing to relight with, a clear error.
  io.inputs["lights"] = {light("b", {0, 0, 1}, 0.0, true)};
  CHECK_THROWS_WITH_AS(stages::run_collect_directions(io),
                       doctest::Contains("every picture was skipped"), UserError);
}
