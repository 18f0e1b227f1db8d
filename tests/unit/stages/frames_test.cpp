#include "stages/frames.h"

#include <doctest/doctest.h>

#include <cmath>

#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include <filesystem>
#include <nlohmann/json.hpp>
#include "math/latlong.h"
#include "math/sphere.h"
#include "stage_test_helpers.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

TEST_CASE("frames: the contact sheet tiles frames on a square grid with gutters") {
  std::vector<Image> frames;
  for (int k = 0; k < 5; ++k) frames.emplace_back(8, 4, 3, static_cast<float>(k + 1));
  Image s = contact_sheet(frames, 4);  // tiles shrink by 2 to 4 x 2
  CHECK(s.width == 3 * 4 + 4 * 2);
  CHECK(s.height == 2 * 2 + 3 * 2);
  CHECK(s.at(2, 2, 0) == 1.0f);          // first tile
  CHECK(s.at(2 + 4 + 2, 2, 0) == 2.0f);  // second tile
  CHECK(s.at(2, 2 + 2 + 2, 0) == 4.0f);  // fourth tile, second row
  CHECK(s.at(0, 0, 0) == 0.0f);          // gutter
  CHECK(frame_file_name(7, ".exr") == "0007.exr");
}

TEST_CASE("frames: only the outputs are clamped at 0, and how much is reported") {
  // Issue 14: signed differences reach the relit frames; the frames stage writes them clamped
  // and says how many values it clamped (clamped.json).
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "relight_frames_clamp";
  fs::remove_all(dir);
  fs::create_directories(dir / "in");
  Image relit(4, 2, 3, 0.5f);
  relit.at(1, 0, 0) = -0.25f;
  relit.at(2, 1, 2) = -0.25f;
  io::write_image(dir / "in" / frame_file_name(0, ".exr"), relit);
  write_frame_set_index(dir / "in", {0.0});
  StageIO io;
  io.inputs["frames"] = {dir / "in"};
  io.params = {{"exr", "float"}, {"png", false}, {"contact_sheet", false}, {"video", "no"}};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  run_frames(io);
  const Image out = io::read_image(io.output("frames") / frame_file_name(0, ".exr"));
  CHECK(out.at(1, 0, 0) == 0.0f);
  CHECK(out.at(2, 1, 2) == 0.0f);
  CHECK(out.at(0, 0, 0) == 0.5f);
  const auto j = nlohmann::json::parse(read_file_text(io.output("frames") / "clamped.json"));
  CHECK(j["clamped_values"] == 2);
  CHECK(j["clamped_fraction"].get<double>() == doctest::Approx(2.0 / 24.0));
  CHECK(j["clamped_energy_fraction"].get<double>() == doctest::Approx(0.5 / (22 * 0.5 + 0.5)));
  fs::remove_all(dir);
}
