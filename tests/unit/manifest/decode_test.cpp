// What the decoders produce: values, units, resolved paths and source locations.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <numbers>

#include "base/error.h"
#include "base/files.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"

namespace fs = std::filesystem;
using namespace relight::manifest;

namespace {
fs::path repo() { return fs::path(RELIGHT_TEST_DATA).parent_path().parent_path(); }
}  // namespace

TEST_CASE("the sample capture decodes to the values written in it") {
  const fs::path file = repo() / "captures" / "sample" / "capture.yaml";
  CaptureManifest m = load_capture(file);
  CHECK(m.name.value == "sample");
  CHECK(m.camera.response.value == Response::gamma);
  CHECK(m.camera.gamma.value == 2.2);
  REQUIRE(m.conditions.size() == 4);
  const Condition& full = m.conditions[0];
  CHECK(full.id.value == "window_full");
  CHECK(full.id.loc.line == 13);  // "  - id: window_full" (line 13, value at column 9)
  CHECK(full.id.loc.col == 9);
  CHECK(full.role.value == Role::reference);
  REQUIRE(full.overlap_of.has_value());
  CHECK(full.overlap_of->value == "window_half");
  REQUIRE(full.brackets.size() == 2);
  REQUIRE(full.brackets[0].shutter.has_value());
  CHECK(full.brackets[0].shutter->value == doctest::Approx(1.0 / 60.0));
  CHECK(full.brackets[1].shutter->value == doctest::Approx(1.0 / 15.0));
  CHECK(full.brackets[0].image.value ==
        (repo() / "captures/sample/images/window_full_0.png").lexically_normal());
  CHECK(full.aperture->value == 8.0);
  CHECK(full.iso->value == 100.0);
  REQUIRE(full.probe.has_value());
  CHECK(full.probe->format.value == ProbeFormat::mirror_ball);
  CHECK(full.probe->circle->value.r == 3.0);
  // Separate images/shutters lists become brackets in order.
  const Condition& half = m.conditions[1];
  REQUIRE(half.brackets.size() == 2);
  CHECK(half.brackets[1].shutter->value == doctest::Approx(1.0 / 8.0));
  CHECK(half.brackets[1].image.value.filename() == "window_half_1.png");
  // Stops with a base shutter; a manual light in degrees stored in radians.
  const Condition& lamp = m.conditions[2];
  CHECK(lamp.tinted.value);
  CHECK(lamp.shutter->value == doctest::Approx(0.25));
  CHECK(lamp.brackets[0].stops->value == -2.0);
  CHECK(!lamp.brackets[0].shutter.has_value());
  CHECK(lamp.aperture->value == 8.0);
  REQUIRE(lamp.lights.size() == 1);
  CHECK(lamp.lights[0].kind == LightSelection::Kind::direction);
  CHECK(lamp.lights[0].theta == doctest::Approx(std::numbers::pi / 3));
  CHECK(lamp.lights[0].phi == doctest::Approx(-std::numbers::pi / 4));
  CHECK(m.conditions[3].brackets[1].shutter->value == 2.0);  // "2s"
  CHECK(m.reference() == &m.conditions[0]);
  CHECK(m.dark_room() == &m.conditions[3]);
  CHECK(m.find_condition("lamp") == &m.conditions[2]);
  REQUIRE(m.colour_patches.size() == 1);
  CHECK(m.colour_patches[0].rect.value.w == 2);
  REQUIRE(m.mask_sets.size() == 1);
  CHECK(m.mask_sets[0].name.value == "low_freq");
  CHECK(m.mask_sets[0].masks.size() == 4);
  CHECK(m.mask_sets[0].masks[2].condition.value == "lamp");
}

TEST_CASE("load_capture throws every problem at once, each with FILE:LINE:COL") {
  const fs::path file = repo() / "tests/manifests/invalid/unknown_top_key.yaml";
  try {
    load_capture(file);
    FAIL("expected a UserError");
  } catch (const relight::UserError& e) {
    std::string text = e.what();
    CHECK(text.find(file.string() + ":2:1: expected 'conditions'") != std::string::npos);
    CHECK(text.find(file.string() + ":3:1: unknown key 'condtions', did you mean 'conditions'?") !=
          std::string::npos);
  }
}

namespace {
// The valid office pipeline with an integrate section (the office-room planner reads it only
// for Voronoi bases, so the valid corpus leaves it out; decoding keeps any stage's params).
fs::path office_with_integrate() {
  std::string text = relight::read_file_text(repo() / "tests/manifests/valid/pipeline_office.yaml");
  const auto at = text.find("stages:\n");
  REQUIRE(at != std::string::npos);
  text.insert(at + 8, "  integrate: {kind: gaussian, sigma: 7}\n");
  for (auto up = text.find("../../../"); up != std::string::npos; up = text.find("../../../"))
    text.replace(up, 9, repo().string() + "/");  // paths from the corpus folder, made absolute
  const fs::path file = fs::temp_directory_path() / "relight_decode_pipeline_office.yaml";
  std::ofstream(file) << text;
  return file;
}
}  // namespace

TEST_CASE("a pipeline decodes with its overrides and keeps param locations") {
  const fs::path file = office_with_integrate();
  PipelineManifest p = load_pipeline(file, {"render.rotations=4", "stages.integrate.sigma=12"});
  CHECK(p.kind.value == PipelineKind::office_room);
  REQUIRE(p.render.rotations.value.size() == 4);
  CHECK(p.render.rotations.value[1] == 90.0);
  CHECK(p.render.rotations.loc.file == "--set render.rotations=4");
  const StageParams* integrate = p.stage("integrate");
  REQUIRE(integrate != nullptr);
  CHECK(integrate->params["kind"] == "gaussian");
  CHECK(integrate->params["sigma"] == 12);
  CHECK(integrate->where("kind").line > 0);
  CHECK(integrate->where("kind").file == file.string());
  CHECK(p.stage("relight") == nullptr);
  CHECK(p.outputs.exr.value == ExrOutput::float32);
  CHECK(p.render.normalise.value == Normalise::none);
}

TEST_CASE("a bad override is reported with the --set text") {
  const fs::path file = office_with_integrate();
  Problems problems;
  auto p = check_pipeline(file, problems, {"render.rotatoins=360", "stages.integrate.sigma=-3"});
  CHECK(!p.has_value());
  problems.sort();
  CHECK(problems.str() ==
        "--set stages.integrate.sigma=-3: stages.integrate.sigma: expected a number in (0, 180], "
        "found -3\n"
        "--set render.rotatoins=360: render: unknown key 'rotatoins', did you mean "
        "'rotations'?");
}
