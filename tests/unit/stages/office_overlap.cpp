// Overlap removal (thesis 5.4.3) with masks drawn wider than the windows (the low_freq mask
// sets): the full window's processed probe holds only the window's top half (full - half), and
// the half window's wide mask covers that light. Subtracting the half window's mask from the full
// window's left a strip with almost none of the full window's light, and units probe then divided
// the env map's energy in the strip by that almost-nothing (office_room weights 5.6 instead of
// ~0.5, relative RMSE 18-47 against truth on a 64x32 working resolution).
#include <doctest/doctest.h>

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/integrate.h"
#include "stages/lighting_basis_masks.h"
#include "stages/optimise.h"

namespace fs = std::filesystem;
using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

namespace {

constexpr int kW = 16, kH = 8;

Image block(float background, int x0, int y0, int bw, int bh, float value) {
  Image m(kW, kH, 3, background);
  for (int y = y0; y < y0 + bh; ++y)
    for (int x = x0; x < x0 + bw; ++x)
      for (int c = 0; c < 3; ++c) m.at(x, y, c) = value;
  return m;
}

Image mask_image(int x0, int y0, int bw, int bh) {
  Image m(kW, kH, 1, 0.0f);
  for (int y = y0; y < y0 + bh; ++y)
    for (int x = x0; x < x0 + bw; ++x) m.at(x, y) = 1.0f;
  return m;
}

}  // namespace

TEST_CASE("overlap removal keeps the full window's light in its mask when masks are wide") {
  const fs::path dir = fs::temp_directory_path() /
                       fs::path(temporary_path_beside("relight_office_overlap").filename());
  fs::create_directories(dir);
  // Condition 0: full window minus half window = the window's top half (rows 1-2, columns 4-7),
  // in a faint halo (rows 0-2, columns 3-8). Condition 1: the half window (rows 3-4, halo to
  // row 5). Condition 2: the dark room.
  Image p0 = block(0.0f, 3, 0, 6, 3, 0.01f);
  Image p1 = block(0.0f, 3, 3, 6, 3, 0.01f);
  for (int y = 1; y <= 4; ++y)
    for (int x = 4; x <= 7; ++x)
      for (int c = 0; c < 3; ++c) (y <= 2 ? p0 : p1).at(x, y, c) = 1.0f;
  const Image p2(kW, kH, 3, 0.01f);
  // The env map: 3x the top half's light, 5x the bottom half's, 0.5 elsewhere.
  Image env(kW, kH, 3, 0.5f);
  for (std::size_t i = 0; i < env.data.size(); ++i) {
    if (p0.data[i] > 0.5f) env.data[i] = 3.0f;
    if (p1.data[i] > 0.5f) env.data[i] = 5.0f;
  }
  io::write_image(dir / "p0.exr", p0);
  io::write_image(dir / "p1.exr", p1);
  io::write_image(dir / "p2.exr", p2);
  io::write_image(dir / "env.exr", env);
  // Wide (low-frequency) masks: the full window's covers rows 0-5, the half window's rows 1-5.
  io::write_image(dir / "m0.png", mask_image(3, 0, 6, 6), {io::ExrPixelType::float32, 8});
  io::write_image(dir / "m1.png", mask_image(3, 1, 6, 5), {io::ExrPixelType::float32, 8});
  StageIO io;
  io.params = {{"conditions", 3},  {"dark_index", 2},      {"mask_of", {0, 1}},
               {"units", "probe"}, {"overlaps", {{0, 1}}}, {"rotations_deg", {0.0}}};
  io.output_dir = dir / "basis";
  fs::create_directories(io.output_dir);
  io.inputs["envmap"] = {dir / "env.exr"};
  io.inputs["masks"] = {dir / "m0.png", dir / "m1.png"};
  io.inputs["probes"] = {dir / "p0.exr", dir / "p1.exr", dir / "p2.exr"};
  run_lighting_basis(io);
  const Weights w = read_weights(io.output_dir / "weights.rla", io.output_dir / "weights.json");
  REQUIRE(w.lights == 3);
  // Each condition's weight: the env map's energy over the probe's in the mask it should get
  // (condition 0: rows 0-2, condition 1: rows 3-5, columns 3-8).
  const auto solid = math::latlong_row_solid_angles(kW, kH);
  auto ratio = [&](const Image& probe, int y0, int y1) {
    double e = 0.0, p = 0.0;
    for (int y = y0; y <= y1; ++y)
      for (int x = 3; x <= 8; ++x) {
        e += env.at(x, y, 0) * solid[static_cast<std::size_t>(y)];
        p += probe.at(x, y, 0) * solid[static_cast<std::size_t>(y)];
      }
    return e / p;
  };
  const double want0 = ratio(p0, 0, 2), want1 = ratio(p1, 3, 5);
  CHECK(want0 < 4.0);  // the ratio of a mask holding the light: ~3, the env map's gain
  for (int c = 0; c < 3; ++c) {
    // Before the fix condition 0's mask was row 0 alone: 0.5 / 0.01 = 50.
    CHECK(w.at(0, 0, c) == doctest::Approx(want0).epsilon(1e-4));
    CHECK(w.at(0, 1, c) == doctest::Approx(want1).epsilon(1e-4));
  }
  // The masks stay disjoint: 18 pixels each, none counted twice.
  const auto info = nlohmann::json::parse(read_file_text(io.output_dir / "basis.json"));
  CHECK(info["pixels"][0] == 18);
  CHECK(info["pixels"][1] == 18);
}

TEST_CASE("overlap removal without probes: mask k loses mask j (units envmap)") {
  std::vector<std::uint8_t> k = {1, 1, 1, 0}, j = {0, 1, 1, 1};
  remove_overlap(k, j, Image{}, Image{});
  CHECK(k == std::vector<std::uint8_t>{1, 0, 0, 0});
  CHECK(j == std::vector<std::uint8_t>{0, 1, 1, 1});
}
