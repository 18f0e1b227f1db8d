#include "stages/frames.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stage_test_helpers.h"
#include "stages/frames_encode.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;
namespace fs = std::filesystem;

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

TEST_CASE("frames: the 8-bit sRGB codes are exactly the display PNG's") {
  for (double stops : {0.0, 1.5, -3.0}) {
    CAPTURE(stops);
    const Srgb8Encoder enc(stops);
    const float scale = static_cast<float>(std::exp2(stops));
    auto reference = [&](float v) {
      return static_cast<int>(std::lround(
          std::clamp(static_cast<double>(io::srgb_from_linear(v * scale)), 0.0, 1.0) * 255));
    };
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.1f, 1.3f);
    int mismatches = 0;
    for (int i = 0; i < 200000; ++i) {
      const float v = i < 100000 ? u(rng) / scale : std::ldexp(u(rng), -(i % 20)) / scale;
      mismatches += enc(v) != reference(v);
    }
    // Every code boundary and its neighbouring floats.
    for (int n = 1; n <= 255; ++n) {
      float lo = 0, hi = 1.0f / scale;
      for (int it = 0; it < 60; ++it) {
        const float mid = 0.5f * (lo + hi);
        (reference(mid) >= n ? hi : lo) = mid;
      }
      for (float v : {std::nextafter(hi, 0.0f), hi, std::nextafter(hi, 2.0f)})
        mismatches += enc(v) != reference(v);
    }
    CHECK(mismatches == 0);
    CHECK(enc(std::nanf("")) == 0);
    CHECK(enc(1e30f) == 255);
  }
}

TEST_CASE("frames: the encoder writes EXR, PNG and the sheet from frames in memory") {
  const fs::path dir = fs::temp_directory_path() / "relight_frames_test_encoder";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int w = 6, h = 4, n = 5;
  FrameEncodeOptions o;
  o.threads = 2;
  o.batch = 2;  // batches of 2, 2 and 1
  std::vector<int> composed;
  FrameEncoder enc(dir, w, h, n, o, [&](int k, const float* planar, float* rgb) {
    for (int q = 0; q < w * h; ++q)
      for (int c = 0; c < 3; ++c) rgb[q * 3 + c] = planar[c * w * h + q];
    (void)k;
  });
  std::vector<float> planar(static_cast<std::size_t>(3 * w * h));
  for (int k = 0; k < n; ++k) {
    for (int c = 0; c < 3; ++c)
      for (int q = 0; q < w * h; ++q)
        planar[static_cast<std::size_t>(c * w * h + q)] = 0.1f * k + 0.01f * q + 0.2f * c;
    enc.add(k, planar.data());
  }
  enc.finish();
  for (int k = 0; k < n; ++k) {
    const Image e = io::read_image(dir / frame_file_name(k, ".exr"));
    REQUIRE(e.width == w);
    CHECK(e.at(3, 2, 1) == doctest::Approx(0.1 * k + 0.01 * (2 * w + 3) + 0.2).epsilon(1e-3));
    const Image p = io::read_image(dir / frame_file_name(k, ".png"));
    CHECK(p.at(3, 2, 1) == doctest::Approx(io::srgb_from_linear(e.at(3, 2, 1))).epsilon(0.01));
  }
  CHECK(fs::exists(dir / kContactSheetFile));
  fs::remove_all(dir);
}

TEST_CASE("frames: only the outputs are clamped at 0, and how much is reported") {
  // Issue 14: signed differences reach the relit frames; the frames stage writes them clamped
  // and says how many values it clamped (clamped.json).
  const fs::path dir = fs::temp_directory_path() / "relight_frames_clamp";
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  const int w = 4, h = 2;
  // Two lights: image 0 is 0.5 everywhere, image 1 is 1 at two values; weights (1, -0.75)
  // make those two values -0.25 and leave the others 0.5.
  artifacts::Stack stack = artifacts::Stack::in_memory(2, w, h, io::DType::f32);
  for (int q = 0; q < 3 * w * h; ++q) {
    stack.f32_row(0)[q] = 0.5f;
    stack.f32_row(1)[q] = 0.0f;
  }
  stack.f32_row(1)[0 * w * h + 1] = 1.0f;      // R of pixel (1, 0)
  stack.f32_row(1)[2 * w * h + w + 2] = 1.0f;  // B of pixel (2, 1)
  artifacts::write_stack(dir / "stack.rla", stack);
  artifacts::Weights wt;
  wt.rotations = 1;
  wt.lights = 2;
  wt.angles_deg = {0.0};
  wt.w = {1.0, 1.0, 1.0, -0.75, -0.75, -0.75};
  artifacts::write_weights(dir, wt);
  StageIO io;
  io.inputs = {{"stack", {dir / "stack.rla"}},
               {"weights", {dir / "weights.rla"}},
               {"angles", {dir / "weights.json"}}};
  io.params = {{"normalise", "none"},
               {"exr", "float"},
               {"png", false},
               {"contact_sheet", false},
               {"video", "no"}};
  io.output_dir = dir / "out";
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
