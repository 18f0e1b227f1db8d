#include "artifacts/directions.h"

#include <doctest/doctest.h>

#include <cmath>

#include "artifact_test_util.h"
#include "base/files.h"
#include "math/vec.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

namespace {

LightSet sample_lights() {
  LightSet s;
  s.directions = {{0, 1, 0}, {0, -1, 0}, math::normalize(math::Vec3{1, 2, 3}), {1, 0, 0}};
  s.intensities = {{1, 1, 1}, {0.5, 2, 3}, {1e-300, 1, 1e300}, {7, 7, 7}};
  return s;
}

}  // namespace

TEST_CASE("directions: directions.json round trip, both layouts, poles and extreme intensities") {
  ScratchDir dir;
  const LightSet s = sample_lights();
  for (const auto& [indent, newline] : {std::pair{1, false}, std::pair{2, true}}) {
    const auto p = dir / "directions.json";
    write_light_set(p, s, indent, newline);
    const std::string bytes = read_bytes(p);
    CHECK((bytes.back() == '\n') == newline);
    CHECK(bytes == light_set_to_json(s).dump(indent) + (newline ? "\n" : ""));
    const LightSet r = read_light_set(p);
    REQUIRE(r.directions.size() == 4);
    for (std::size_t i = 0; i < 4; ++i) {
      CHECK(r.directions[i].x == s.directions[i].x);
      CHECK(r.directions[i].y == s.directions[i].y);
      CHECK(r.directions[i].z == s.directions[i].z);
    }
    CHECK(r.intensities == s.intensities);
  }
}

TEST_CASE("directions: a short, damaged or missing directions.json gives an error naming it") {
  ScratchDir dir;
  const auto p = dir / "directions.json";
  CHECK(names_file(user_error([&] { read_light_set(p); }), p));
  write_light_set(p, sample_lights());
  truncate_to(p, read_bytes(p).size() / 2);
  const std::string m = user_error([&] { read_light_set(p); });
  CHECK(names_file(m, p));
  CHECK(m.find("not valid JSON") != std::string::npos);
  write_bytes(p, R"({"directions": [[0, 0, 2]], "intensities": [[1, 1, 1]]})");
  CHECK(user_error([&] { read_light_set(p); }) ==
        p.string() + ": directions[0] must be a unit vector, found length 2");
  write_bytes(p, R"({"directions": [[0, 0, 1]], "intensities": [[1, 0, 1]]})");
  CHECK(user_error([&] { read_light_set(p); }) ==
        p.string() + ": intensities[0] must be > 0, found 0");
  write_bytes(p, R"({"directions": [], "intensities": []})");
  CHECK(user_error([&] { read_light_set(p); }) == p.string() + ": no lights");
}

TEST_CASE("directions: light.json round trip keeps every field as written") {
  ScratchDir dir;
  const auto p = dir / "light.json";
  const nlohmann::json j = {
      {"condition", "c07"}, {"source", "detected"}, {"direction", {0.0, 0.0, 1.0}},
      {"confidence", 0.0},  {"theta_deg", 0.0},     {"detector", {{"peak", 1e30}, {"pixels", 3}}}};
  write_light_record(p, j);
  CHECK(read_bytes(p) == j.dump(1));
  const LightRecord r = read_light_record(p);
  CHECK(r.condition == "c07");
  CHECK(r.source == "detected");
  CHECK(r.direction.z == 1.0);
  CHECK(r.confidence == 0.0);
  CHECK(r.json == j);
}

TEST_CASE("directions: a light.json without its fields, or short, is refused naming the file") {
  ScratchDir dir;
  const auto p = dir / "light.json";
  nlohmann::json j = {{"condition", "c0"}, {"direction", {0.0, 0.6, 0.8}}};
  const std::string expected =
      p.string() + ": expected a light.json with condition, direction [x, y, z] and confidence";
  CHECK(user_error([&] { write_light_record(p, j); }) == expected);
  CHECK_FALSE(std::filesystem::exists(p));
  j["confidence"] = 1.0;
  j["direction"] = {0.0, 0.6, 0.9};
  CHECK(names_file(user_error([&] { write_light_record(p, j); }), p));
  j["direction"] = {0.0, 0.6, 0.8};
  write_light_record(p, j);
  CHECK(read_light_record(p).source.empty());
  truncate_to(p, 10);
  CHECK(names_file(user_error([&] { read_light_record(p); }), p));
  write_bytes(p, "[1, 2]");
  CHECK(user_error([&] { read_light_record(p); }) == expected);
}
