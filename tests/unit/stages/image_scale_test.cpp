// render.image_scale in the stages that read object images or the object mask: the stack
// linearises before it reduces (never area-averaging gamma-encoded code values), its pixel list
// is the reduced mask's non-zero pixels, the background reduces the mask the same way, and
// evaluate compares reduced frames against a capture-resolution truth at the truth's size
// (upsampled: the resolution's loss is counted) and at their own.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/resize.h"
#include "artifacts/stack.h"
#include "artifacts/weights.h"
#include "stages/background.h"
#include "stages/evaluate.h"
#include "stages/frames.h"
#include "stages/stack.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("relight_image_scale_" + name + "_" + std::to_string(std::random_device{}()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// An 8-bit-representable RGB image (multiples of 1/255) with strong pixel-to-pixel contrast,
/// where averaging code values and averaging radiances differ.
Image code_image(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  Image im(w, h, 3);
  for (float& v : im.data) v = static_cast<float>(u(rng)) / 255.0f;
  return im;
}

Image disc(int w, int h) {
  Image m(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot(x + 0.5 - w / 2.0, y + 0.5 - h / 2.0) < 0.35 * h) m.at(x, y) = 1.0f;
  return m;
}

}  // namespace

TEST_CASE("stack at image scale 0.5: linearised, then area-reduced, pixel list of the mask") {
  const fs::path dir = fresh_dir("stack");
  const int w = 13, h = 9;  // odd: 7x5 at 0.5, partial footprints at every edge
  std::vector<Image> codes;
  StageIO io;
  for (int i = 0; i < 3; ++i) {
    codes.push_back(code_image(w, h, 11u + static_cast<unsigned>(i)));
    const fs::path f = dir / ("im" + std::to_string(i) + ".png");
    io::write_image(f, codes.back());
    io.inputs["images"].push_back(f);
  }
  const Image mask = disc(w, h);
  io::write_image(dir / "mask.png", mask);
  io.inputs["mask"] = {dir / "mask.png"};
  io.params = {{"precision", "f32"}, {"linearise", "auto"}, {"gamma", 2.2}, {"image_scale", 0.5}};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  run_stack(io);

  const Stack s = Stack::map_file(io.output("stack.rla"), io.output("pixels.rla"));
  const StackView v = s.view();
  REQUIRE(v.width == 7);
  REQUIRE(v.height == 5);
  REQUIRE(v.images == 3);
  // The pixel list: exactly the non-zero pixels of the area-reduced mask (coverage > 0).
  const Image small_mask = math::scale_area(mask, 0.5);
  std::size_t covered = 0;
  for (float m : small_mask.data) covered += m > 0.0f ? 1 : 0;
  CHECK(v.stored == covered);
  CHECK(covered < small_mask.pixel_count());  // the disc does not cover everything
  double diff_wrong_order = 0;
  for (int i = 0; i < 3; ++i) {
    Image lin = io::read_image(io.inputs["images"][static_cast<std::size_t>(i)]);
    Image encoded_avg = math::scale_area(lin, 0.5);  // averaging code values (wrong)
    linearise_gamma(lin, 2.2);
    const Image want = math::scale_area(lin, 0.5);
    linearise_gamma(encoded_avg, 2.2);
    const Image got = stack_image(v, i);
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 7; ++x)
        for (int c = 0; c < 3; ++c) {
          if (small_mask.at(x, y) <= 0.0f) {
            CHECK(got.at(x, y, c) == 0.0f);  // not stored
            continue;
          }
          CHECK(got.at(x, y, c) == doctest::Approx(want.at(x, y, c)).epsilon(1e-5));
          diff_wrong_order += std::abs(got.at(x, y, c) - encoded_avg.at(x, y, c));
        }
  }
  CHECK(diff_wrong_order > 0.5);  // gamma-then-average is measurably not what was stored
  fs::remove_all(dir);
}

TEST_CASE("stack, frames and evaluate reject an image scale outside 0 < scale <= 1") {
  for (double bad : {0.0, -0.5, 1.5}) {
    StageIO io;
    io.params = {{"image_scale", bad}};
    io.inputs["images"] = {"/nonexistent.png"};
    CHECK_THROWS_AS(run_stack(io), UserError);
    io.params = {{"image_scale", bad}};
    CHECK_THROWS_AS(run_frames(io), UserError);
    io.params = {{"mode", "truth"}, {"image_scale", bad}};
    CHECK_THROWS_AS(run_evaluate(io), UserError);
  }
}

TEST_CASE("frames at image scale 0.5 composite through the area-reduced mask") {
  const fs::path dir = fresh_dir("background");
  const int W = 16, H = 12;
  const Image mask = disc(W, H);
  io::write_image(dir / "mask.png", mask);
  const Image small_mask = math::scale_area(mask, 0.5);
  // A one-image 8x6 stack of radiance 5 under one weight of 1 (normalise none): the relit
  // object is 5 everywhere.
  artifacts::Stack stack = artifacts::Stack::in_memory(1, 8, 6, io::DType::f32);
  std::fill(stack.f32_row(0), stack.f32_row(0) + 3 * 8 * 6, 5.0f);
  artifacts::write_stack(dir / "stack.rla", stack);
  artifacts::Weights wt;
  wt.rotations = 1;
  wt.lights = 1;
  wt.angles_deg = {0.0};
  wt.w = {1.0, 1.0, 1.0};
  artifacts::write_weights(dir, wt);
  Image env(16, 8, 3, 1.0f);  // uniform: background radiance 1 everywhere
  io::write_image(dir / "env.exr", env);
  StageIO t;
  t.params = {{"width", 8}, {"height", 6}};
  t.inputs["envmap"] = {dir / "env.exr"};
  t.output_dir = dir / "table";
  fs::create_directories(t.output_dir);
  run_background(t);
  StageIO io;
  io.params = {{"image_scale", 0.5}, {"normalise", "none"}, {"video", "no"}};
  io.inputs = {{"stack", {dir / "stack.rla"}},
               {"weights", {dir / "weights.rla"}},
               {"angles", {dir / "weights.json"}},
               {"envmap", {dir / "env.exr"}},
               {"background", {t.output("table")}},
               {"mask", {dir / "mask.png"}}};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  run_frames(io);
  const Image out = io::read_image(io.output("frames") / "0000.exr");
  REQUIRE(out.width == 8);
  REQUIRE(out.height == 6);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      const double m = small_mask.at(x, y);
      // EXR half: 11 bits of mantissa.
      CHECK(out.at(x, y, 0) == doctest::Approx(m * 5.0 + (1.0 - m) * 1.0).epsilon(1e-3));
    }
  // At scale 1 the same 8x6 frames do not match the 16x12 mask: a clear error.
  io.params = {{"image_scale", 1.0}, {"normalise", "none"}, {"video", "no"}};
  fs::remove_all(io.output_dir);
  fs::create_directories(io.output_dir);
  CHECK_THROWS_WITH_AS(run_frames(io), doctest::Contains("16x12"), UserError);
  fs::remove_all(dir);
}

TEST_CASE("evaluate: reduced frames against a full-resolution truth, at both resolutions") {
  const fs::path dir = fresh_dir("evaluate");
  const int W = 24, H = 16;
  // A truth with detail a 2x reduction loses (a checkerboard of 1-pixel squares on a ramp).
  Image truth(W, H, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c)
        truth.at(x, y, c) = static_cast<float>(1.0 + 0.1 * x + ((x + y) % 2 ? 0.5 : 0.0));
  io::write_image(dir / "truth_0000.exr", truth);
  const Image mask = disc(W, H);
  io::write_image(dir / "mask.png", mask);
  // The frames: the truth reduced exactly as the stack reduces images.
  fs::create_directories(dir / "frames");
  io::write_image(dir / "frames" / "0000.exr", math::scale_area(truth, 0.5));
  write_frame_set_index(dir / "frames", {0.0});
  StageIO io;
  io.params = {{"mode", "truth"}, {"image_scale", 0.5}};
  io.inputs["frames"] = {dir / "frames"};
  io.inputs["truth"] = {dir / "truth_0000.exr"};
  io.inputs["mask"] = {dir / "mask.png"};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  run_evaluate(io);
  const auto m = nlohmann::json::parse(read_file_text(io.output("metrics.json")));
  CHECK(m["resolution"]["frames"] == nlohmann::json({12, 8}));
  CHECK(m["resolution"]["reference"] == nlohmann::json({24, 16}));
  // At the frames' resolution the frames are the reduced truth: no error.
  CHECK(m["summary_at_frame_resolution"]["mean_relative_rmse"].get<double>() < 1e-6);
  // At the truth's resolution the lost checkerboard counts: the upsampled frame misses the
  // +-0.25 alternation at least (relative RMSE of about 0.25 / 2.4 here).
  const double reported = m["summary"]["mean_relative_rmse"].get<double>();
  const Image up = math::resize_bilinear(math::scale_area(truth, 0.5), W, H);
  const ImageError e = compare_images(up, truth, &mask);
  CHECK(reported == doctest::Approx(e.relative_rmse).epsilon(1e-6));
  CHECK(reported > 0.05);
  CHECK(reported < 0.3);

  // Frames of another size than the truth or its reduction: a clear error.
  fs::remove_all(dir / "frames");
  fs::create_directories(dir / "frames");
  io::write_image(dir / "frames" / "0000.exr", Image(10, 8, 3, 1.0f));
  write_frame_set_index(dir / "frames", {0.0});
  CHECK_THROWS_WITH_AS(run_evaluate(io), doctest::Contains("12x8"), UserError);
  fs::remove_all(dir);
}
