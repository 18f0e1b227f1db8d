// Tests of the fitted-basis stages through their run functions: relight_basis relights
// coefficient planes under a uniform sky to the analytic integral (4 pi for the constant PTM
// term with every direction taken by its nearest light), and clamps a fitted function that
// goes negative to 0 (no negative light in a frame, counted in used.json); fit_ptm refuses
// 5 lights with a clear reason and, when asked to skip, records it instead.
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "artifacts/basis.h"
#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/sphere.h"
#include "stage_test_helpers.h"
#include "stages/stage.h"

namespace fs = std::filesystem;
using namespace relight;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("relight_basis_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<math::Vec3> upper_lights(int n) {
  std::vector<math::Vec3> out;
  for (const auto& d : ls_test::fibonacci_directions(2 * n))
    if (d.z > 0 && static_cast<int>(out.size()) < n) out.push_back(d);
  return out;
}

}  // namespace

TEST_CASE("relight_basis: analytic value under a uniform sky, negative light clamped") {
  const fs::path d = fresh_dir("relight");
  const auto lights = ls_test::light_set(upper_lights(20));
  artifacts::write_light_set(d / "directions.json", lights);
  io::write_image(d / "env.exr", Image(32, 16, 3, 1.0f));
  write_file_atomic(d / "weights.json", R"({"angles_deg": [0, 90]})");
  math::LightBasis ptm;
  ptm.model = math::BasisModel::ptm;
  write_file_atomic(d / "basis.json", artifacts::basis_to_json(ptm).dump());
  artifacts::Stack c = artifacts::Stack::in_memory(6, 2, 1, io::DType::f32);
  for (int ch = 0; ch < 3; ++ch) {
    c.f32_row(5)[ch * 2 + 0] = 1.0f;   // pixel 0: the constant 1
    c.f32_row(5)[ch * 2 + 1] = -1.0f;  // pixel 1: negative everywhere
  }
  artifacts::write_stack(d / "coefficients.rla", c);
  stages::StageIO io;
  io.params = {{"normalise", "none"}, {"exposure_stops", 0}, {"outside", "nearest"}};
  io.inputs = {{"bases", {d / "basis.json"}},
               {"coefficients", {d / "coefficients.rla"}},
               {"lights", {d / "directions.json"}},
               {"envmap", {d / "env.exr"}},
               {"angles", {d / "weights.json"}}};
  io.output_dir = d / "out";
  fs::create_directories(io.output_dir);
  stages::find_stage_kind("relight_basis")->run(io);
  for (const char* f : {"0000.exr", "0001.exr"}) {
    const Image img = io::read_image(io.output_dir / "relit" / f);
    REQUIRE(img.width == 2);
    for (int ch = 0; ch < 3; ++ch) {
      CHECK(img.at(0, 0, ch) == doctest::Approx(math::kFourPi).epsilon(1e-5));
      CHECK(img.at(1, 0, ch) == 0.0f);
    }
  }
  const auto used = nlohmann::json::parse(read_file_text(io.output_dir / "used.json"));
  CHECK(used["name"] == "ptm");
  CHECK(used["clamped_values"] == 6);
}

TEST_CASE("fit_ptm: 5 lights fail with the reason, or are recorded as skipped") {
  const fs::path d = fresh_dir("fit");
  const auto lights = ls_test::light_set(upper_lights(5));
  artifacts::write_light_set(d / "directions.json", lights);
  artifacts::Stack st = artifacts::Stack::in_memory(5, 3, 2, io::DType::f32);
  artifacts::write_stack(d / "stack.rla", st);
  stages::StageIO io;
  io.params = {{"lambda", 0.001}, {"skip_degenerate", false}};
  io.inputs = {{"stack", {d / "stack.rla"}}, {"lights", {d / "directions.json"}}};
  io.output_dir = d / "out";
  fs::create_directories(io.output_dir);
  const auto* kind = stages::find_stage_kind("fit_ptm");
  REQUIRE(kind != nullptr);
  CHECK_THROWS_WITH_AS(
      kind->run(io), doctest::Contains("fit_ptm: the 5 lights determine only 5 of the 6 ptm terms"),
      UserError);
  io.params["skip_degenerate"] = true;
  kind->run(io);
  const auto j = nlohmann::json::parse(read_file_text(io.output_dir / "basis.json"));
  CHECK(j["skipped"].get<std::string>().find("at least 6 lights") != std::string::npos);
}
