// Compacted stacks (object pixels only) and the background in the relit frames' units.
#include "stages/stack.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stage_test_helpers.h"
#include "stages/background.h"
#include "stages/evaluate.h"
#include "stages/frames.h"
#include "stages/integrate.h"
#include "stages/light_directions.h"
#include "stages/relight.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;
namespace fs = std::filesystem;
using ls_test::all_frames;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("relight_ls_compact_" + name + "_" + std::to_string(std::random_device{}()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<Image> random_images(int n, int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Image> out;
  for (int i = 0; i < n; ++i) {
    Image img(w, h, 3);
    for (float& v : img.data) v = u(rng);
    out.push_back(std::move(img));
  }
  return out;
}

Stack make_stack(const std::vector<Image>& images, io::DType dtype,
                 std::vector<std::uint32_t> index = {}) {
  Stack s = Stack::in_memory(static_cast<int>(images.size()), images[0].width, images[0].height,
                             dtype, std::move(index));
  for (std::size_t i = 0; i < images.size(); ++i) s.set_image(static_cast<int>(i), images[i]);
  return s;
}

/// A disc-shaped object mask with soft (fractional) edge pixels.
Image disc_mask(int w, int h) {
  Image m(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double r = std::hypot(x + 0.5 - w * 0.45, y + 0.5 - h * 0.5) / (0.35 * h);
      m.at(x, y, 0) = static_cast<float>(std::clamp(4.0 * (1.0 - r), 0.0, 1.0));
    }
  return m;
}

Weights random_weights(int k, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Weights w;
  w.rotations = k;
  w.lights = n;
  for (int f = 0; f < k; ++f) w.angles_deg.push_back(15.0 * f);
  w.w.resize(static_cast<std::size_t>(k) * n * 3);
  for (double& v : w.w) v = u(rng);
  return w;
}

}  // namespace

TEST_CASE("compacted stack: frames equal the full stack's inside the mask and 0 outside") {
  const int n = 9, w = 23, h = 17, k = 7;
  const auto images = random_images(n, w, h, 5);
  const Image mask = disc_mask(w, h);
  const auto index = object_pixels(mask, "mask");
  REQUIRE(index.size() > 20);
  REQUIRE(index.size() < static_cast<std::size_t>(w * h) / 2);
  const FrameWeights fw = frame_weights(random_weights(k, n, 6), {});
  for (io::DType dtype : {io::DType::f32, io::DType::f16}) {
    CAPTURE(static_cast<int>(dtype));
    const Stack full = make_stack(images, dtype);
    const Stack compact = make_stack(images, dtype, index);
    CHECK(compact.view().compacted());
    CHECK(compact.view().stored_pixels() == index.size());
    CHECK(compact.view().bytes() == n * 3 * index.size() * io::dtype_size(dtype));
    const auto ref = all_frames(full.view(), fw, std::size_t{1} << 30);
    const std::size_t p = full.view().pixels(), row = full.view().row_elements();
    std::vector<bool> inside(p, false);
    for (auto q : index) inside[q] = true;
    // Several block sizes: one frame per product, two, all.
    for (std::size_t block : {std::size_t{1}, 2 * 3 * index.size() * 4, std::size_t{1} << 30}) {
      const auto got = all_frames(compact.view(), fw, block);
      int bad = 0;
      for (int f = 0; f < k; ++f)
        for (int c = 0; c < 3; ++c)
          for (std::size_t q = 0; q < p; ++q) {
            const float g = got[f * row + c * p + q], r = ref[f * row + c * p + q];
            if (inside[q] ? std::abs(g - r) > 1e-5f * std::max(1.0f, std::abs(r)) : g != 0.0f)
              ++bad;
          }
      CHECK(bad == 0);
    }
    // The loop baseline over the compacted stack gives the same frames.
    std::vector<float> loop(row);
    relight_frame_loop(compact.view(), fw, 3, loop.data());
    for (std::size_t q = 0; q < row; ++q)
      REQUIRE(loop[q] == doctest::Approx(inside[q % p] ? ref[3 * row + q] : 0.0f).epsilon(1e-5));
    // Images read back: the stored pixels as stored, 0 elsewhere.
    const Image back = stack_image(compact.view(), 4);
    const Image back_full = stack_image(full.view(), 4);
    for (std::size_t q = 0; q < p; ++q)
      for (int c = 0; c < 3; ++c)
        REQUIRE(back.data[q * 3 + c] == (inside[q] ? back_full.data[q * 3 + c] : 0.0f));
  }
}

TEST_CASE("compacted stack: files, the pixel list, and clear errors") {
  const fs::path dir = fresh_dir("files");
  const int n = 4, w = 12, h = 9;
  const auto images = random_images(n, w, h, 8);
  const auto index = object_pixels(disc_mask(w, h), "mask");
  const Stack compact = make_stack(images, io::DType::f16, index);
  write_stack(dir / "stack.rla", compact);
  write_pixel_list(dir / "pixels.rla", compact);
  const Stack mapped = Stack::map_file(dir / "stack.rla", dir / "pixels.rla");
  const StackView v = mapped.view();
  CHECK(v.width == w);
  CHECK(v.height == h);
  REQUIRE(v.stored_pixels() == index.size());
  CHECK(std::equal(index.begin(), index.end(), v.pixel_index));
  const Image a = stack_image(v, 2), b = stack_image(compact.view(), 2);
  CHECK(a.data == b.data);
  // Without its pixel list a compacted stack is refused, naming the file and the fix.
  CHECK_THROWS_WITH_AS(Stack::map_file(dir / "stack.rla"),
                       doctest::Contains("needs its pixel list"), UserError);
  // A pixel list of another mask is refused.
  const Stack other = make_stack(images, io::DType::f16, {0, 1, 2});
  write_pixel_list(dir / "other.rla", other);
  CHECK_THROWS_WITH_AS(Stack::map_file(dir / "stack.rla", dir / "other.rla"),
                       doctest::Contains("holds 3 pixels"), UserError);
  // An all-black mask has no object.
  CHECK_THROWS_WITH_AS(object_pixels(Image(3, 2, 1, 0.0f), "m.png"),
                       doctest::Contains("m.png: the object mask has no object pixel"), UserError);
  fs::remove_all(dir);
}

TEST_CASE("compacted stack: the stack, relight and evaluate stages with and without a mask") {
  // A small capture on disk: 8-bit PNG images and an object mask.
  const fs::path dir = fresh_dir("stages");
  const int n = 6, w = 16, h = 12;
  const auto images = random_images(n, w, h, 12);
  std::vector<fs::path> paths;
  for (int i = 0; i < n; ++i) {
    paths.push_back(dir / ("img_" + std::to_string(i) + ".png"));
    io::write_image(paths.back(), images[i]);
  }
  Image mask(w, h, 1, 0.0f);
  for (int y = 3; y < 9; ++y)
    for (int x = 2; x < 11; ++x) mask.at(x, y, 0) = 1.0f;
  io::write_image(dir / "mask.png", mask);
  Weights wt = random_weights(3, n, 13);
  write_weights(dir, wt);
  auto run = [&](const std::string& name, void (*fn)(const StageIO&),
                 std::map<std::string, std::vector<fs::path>> inputs, nlohmann::json params) {
    StageIO io;
    io.params = std::move(params);
    io.inputs = std::move(inputs);
    io.output_dir = dir / name;
    fs::create_directories(io.output_dir);
    fn(io);
    return io.output_dir;
  };
  const fs::path s_full =
      run("stack_full", run_stack, {{"images", paths}}, nlohmann::json::object());
  const fs::path s_comp =
      run("stack_comp", run_stack, {{"images", paths}, {"mask", {dir / "mask.png"}}},
          nlohmann::json::object());
  CHECK_FALSE(fs::exists(s_full / "pixels.rla"));
  REQUIRE(fs::exists(s_comp / "pixels.rla"));
  CHECK(fs::file_size(s_comp / "stack.rla") < fs::file_size(s_full / "stack.rla") / 2);
  const nlohmann::json rp = {{"normalise", "max_channel_sum"}, {"exposure_stops", 0.5}};
  const fs::path r_full = run("relight_full", run_relight,
                              {{"stack", {s_full / "stack.rla"}},
                               {"weights", {dir / "weights.rla"}},
                               {"angles", {dir / "weights.json"}}},
                              rp);
  const fs::path r_comp = run("relight_comp", run_relight,
                              {{"stack", {s_comp / "stack.rla"}},
                               {"pixels", {s_comp / "pixels.rla"}},
                               {"weights", {dir / "weights.rla"}},
                               {"angles", {dir / "weights.json"}}},
                              rp);
  const FrameSet ff = read_frame_set(r_full / "relit"), fc = read_frame_set(r_comp / "relit");
  REQUIRE(ff.files.size() == 3);
  REQUIRE(fc.files.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const Image a = io::read_image(ff.files[k]), b = io::read_image(fc.files[k]);
    for (std::size_t q = 0; q < a.pixel_count(); ++q)
      for (int c = 0; c < 3; ++c) {
        const float want = mask.data[q] > 0 ? a.data[q * 3 + c] : 0.0f;
        REQUIRE(b.data[q * 3 + c] == doctest::Approx(want).epsilon(1e-5));
      }
  }
  // Leave-one-light-out within the mask: the same numbers from either stack.
  const auto lights = ls_test::light_set(ls_test::fibonacci_directions(n));
  write_file_atomic(dir / "lights.json", light_set_to_json(lights).dump());
  const nlohmann::json ep = {{"mode", "leave_one_light_out"}, {"interpolation", {"gaussian"}}};
  auto loo = [&](const std::string& name, std::map<std::string, std::vector<fs::path>> in) {
    in["lights"] = {dir / "lights.json"};
    in["mask"] = {dir / "mask.png"};
    const fs::path out = run(name, run_evaluate, std::move(in), ep);
    return nlohmann::json::parse(
        read_file_text(out / "metrics.json"))["leave_one_light_out"]["gaussian"]["summary"];
  };
  const auto m_full = loo("eval_full", {{"stack", {s_full / "stack.rla"}}});
  const auto m_comp =
      loo("eval_comp", {{"stack", {s_comp / "stack.rla"}}, {"pixels", {s_comp / "pixels.rla"}}});
  CHECK(m_full["mean_relative_rmse"].get<double>() > 0.01);
  CHECK(m_comp["mean_relative_rmse"].get<double>() ==
        doctest::Approx(m_full["mean_relative_rmse"].get<double>()).epsilon(1e-6));
  // The compacted stack without its pixel list: a clear error, not a wrong answer.
  CHECK_THROWS_WITH_AS(run("relight_nopix", run_relight,
                           {{"stack", {s_comp / "stack.rla"}},
                            {"weights", {dir / "weights.rla"}},
                            {"angles", {dir / "weights.json"}}},
                           rp),
                       doctest::Contains("give the stack node's pixels.rla as input 'pixels'"),
                       UserError);
  fs::remove_all(dir);
}

TEST_CASE("background: the env map is in the relit object's units in every frame") {
  // A white Lambertian surface facing the camera under a uniform sky of radiance L has
  // radiance L: it must look exactly like the sky behind it, whatever the normalisation
  // (divided by alpha_k, the largest channel sum of frame k's weights) and the exposure.
  const fs::path dir = fresh_dir("units");
  const int n = 400, w = 8, h = 4;
  const float sky[3] = {2.0f, 1.5f, 1.0f};
  Image env(64, 32, 3);
  for (std::size_t q = 0; q < env.pixel_count(); ++q)
    for (int c = 0; c < 3; ++c) env.data[q * 3 + c] = sky[c];
  io::write_image(dir / "env.exr", env);
  // Left half of the image: the white surface (normal +z, albedo 1); right half: background.
  std::vector<ls_test::Surfel> surfels(static_cast<std::size_t>(w) * h,
                                       {{0.0, 0.0, 1.0}, {1.0, 1.0, 1.0}});
  std::vector<std::array<double, 3>> inten;
  for (int i = 0; i < n; ++i) inten.push_back({0.5 + (i % 3) * 0.5, 1.0, 2.0});
  const auto lights = ls_test::light_set(ls_test::fibonacci_directions(n), inten);
  Stack flat = ls_test::lambert_stack(surfels, lights);  // a (w h) x 1 image...
  Stack stack = Stack::in_memory(n, w, h, io::DType::f32);
  for (int i = 0; i < n; ++i)  // ...laid out as w x h
    std::copy(flat.f32_row(i), flat.f32_row(i) + 3 * w * h, stack.f32_row(i));
  write_stack(dir / "stack.rla", stack);
  Image mask(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w / 2; ++x) mask.at(x, y, 0) = 1.0f;
  io::write_image(dir / "mask.png", mask);
  write_weights(dir, integrate_weights(env, lights, {0.0, 120.0}, {}));
  StageIO t;
  t.params = {{"width", w}, {"height", h}};
  t.inputs = {{"envmap", {dir / "env.exr"}}};
  t.output_dir = dir / "table";
  fs::create_directories(t.output_dir);
  run_background(t);
  for (double stops : {0.0, 2.5}) {
    CAPTURE(stops);
    StageIO r;
    r.params = {{"normalise", "max_channel_sum"}, {"exposure_stops", stops}, {"video", "no"}};
    r.inputs = {{"stack", {dir / "stack.rla"}},
                {"weights", {dir / "weights.rla"}},
                {"angles", {dir / "weights.json"}},
                {"envmap", {dir / "env.exr"}},
                {"background", {t.output("table")}},
                {"mask", {dir / "mask.png"}}};
    r.output_dir = dir / "frames";
    fs::remove_all(r.output_dir);
    fs::create_directories(r.output_dir);
    run_frames(r);
    const FrameSet out = read_frame_set(r.output("frames"));
    REQUIRE(out.files.size() == 2);
    for (const auto& f : out.files) {
      const Image img = io::read_image(f);
      for (int c = 0; c < 3; ++c) {
        const double object = img.at(1, 1, c), background = img.at(w - 2, 1, c);
        CAPTURE(c);
        CHECK(background > 0);
        // Point integration of the cosine over 400 cells: within about 1%.
        CHECK(object / background == doctest::Approx(1.0).epsilon(0.02));
      }
    }
    StageIO o = r;
    o.params = {{"normalise", "max_channel_sum"}, {"exposure_stops", stops}};
    o.inputs = {{"stack", {dir / "stack.rla"}},
                {"weights", {dir / "weights.rla"}},
                {"angles", {dir / "weights.json"}}};
    o.output_dir = dir / "relight";
    fs::remove_all(o.output_dir);
    fs::create_directories(o.output_dir);
    run_relight(o);
  }
  // The scale relight records: 2^stops / alpha_k.
  const auto scale = read_frame_scales(dir / "relight" / "relit", 2);
  const Weights wt = read_weights(dir / "weights.rla", dir / "weights.json");
  double sum[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) sum[c] += wt.at(0, i, c);
  CHECK(scale[0] == doctest::Approx(std::exp2(2.5) / std::max({sum[0], sum[1], sum[2]})));
  // Frame sets without a scale (not made by relight) are shown as they are.
  write_frame_set_index(dir, {0.0});
  CHECK(read_frame_scales(dir, 1) == std::vector<double>{1.0});
  write_file_atomic(dir / "frames.json", R"({"angles_deg": [0], "scale": [-1]})");
  CHECK_THROWS_WITH_AS(read_frame_scales(dir, 1),
                       doctest::Contains("scale of frame 0 must be a finite positive number"),
                       UserError);
  fs::remove_all(dir);
}
