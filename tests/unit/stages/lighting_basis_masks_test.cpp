// Masks and the residual mask (5.6, table 5.5), the auto mask-set choice, integration per mask
// (eq. 5.9), weight units and overlapping masks.
#include "stages/lighting_basis_masks.h"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "artifacts/cells.h"
#include "artifacts/directions.h"
#include "artifacts/light_owners.h"
#include "artifacts/masks.h"
#include "artifacts/weights.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/integrate.h"
#include "stages/optimise.h"
#include "stages/voronoi.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;
namespace fs = std::filesystem;

TEST_CASE("the residual mask follows truth table 5.5") {
  // Pixels: (in others, in dark) = (0,0), (1,0), (0,1), (1,1).
  const std::vector<std::vector<std::uint8_t>> others = {{0, 1, 0, 1}};
  const std::vector<std::uint8_t> dark = {0, 0, 1, 1};
  const auto r = residual_mask(others, dark, 4);
  CHECK(r == std::vector<std::uint8_t>{0, 0, 1, 0});  // only dark-and-no-other-light remains
  // No dark-room mask: the residual is everything no other mask covers.
  CHECK(residual_mask(others, {}, 4) == std::vector<std::uint8_t>{1, 0, 1, 0});
}

TEST_CASE("mask integration (eq. 5.9): a uniform map gives each mask its solid angle") {
  const int w = 16, h = 8;
  std::vector<std::vector<std::uint8_t>> masks(2, std::vector<std::uint8_t>(w * h, 0));
  masks[0][3 * w + 4] = 1;    // a one-pixel mask
  masks[1].assign(w * h, 1);  // the dark room's light comes from everywhere
  const MaskBasis b = make_mask_basis(masks, w, h, 1);  // mask 1 becomes the residual
  CHECK(b.pixels(0) == 1);
  CHECK(b.pixels(1) == static_cast<std::size_t>(w * h - 1));
  const Image uniform(w, h, 3, 2.0f);
  const auto wts = integrate_masks(uniform, b);
  CHECK(wts[0] == doctest::Approx(2.0 * math::latlong_pixel_solid_angle(3, w, h)));
  CHECK(wts[0] + wts[3] == doctest::Approx(2.0 * 4.0 * std::numbers::pi));  // the whole sphere
}

TEST_CASE("mask images: polarity and resampling to the map's size") {
  Image mask(4, 2, 1, 0.0f);
  mask.at(1, 0) = 1.0f;
  const auto white = mask_membership(mask, 8, 4, true);
  const auto black = mask_membership(mask, 8, 4, false);
  CHECK(white[0 * 8 + 2] == 1);
  CHECK(white[0 * 8 + 3] == 1);
  CHECK(white[1 * 8 + 2] == 1);
  CHECK(white[0] == 0);
  for (std::size_t i = 0; i < white.size(); ++i) CHECK(white[i] + black[i] == 1);
}

TEST_CASE("the bright-energy fraction separates point-like from diffuse lighting") {
  CHECK(bright_energy_fraction(Image(64, 32, 3, 1.0f)) == doctest::Approx(0.01).epsilon(1e-6));
  Image sun(64, 32, 3, 1e-3f);
  for (int c = 0; c < 3; ++c) sun.at(40, 12, c) = 1e6f;
  CHECK(bright_energy_fraction(sun) > 0.99);
  CHECK(bright_energy_fraction(Image(8, 4, 3, 0.0f)) == 0.0);  // all black: no NaN
  CHECK(choose_mask_set(sun, 0.3).chosen == "high_freq");
  CHECK(choose_mask_set(Image(64, 32, 3, 1.0f), 0.3).chosen == "low_freq");
  CHECK(choose_mask_set(sun, 0.3).reason.find("brightest 1%") != std::string::npos);
}

TEST_CASE("auto mask set on real env maps: Grace is high-frequency, Pisa low (thesis 5.7.3)") {
  const std::filesystem::path dir =
      std::filesystem::path(RELIGHT_SHARED_DATA) / "envmaps/probulator_ict";
  if (!std::filesystem::exists(dir / "grace.hdr") || !std::filesystem::exists(dir / "pisa.hdr")) {
    MESSAGE("skipped: " << dir.string() << " is absent");
    return;
  }
  CHECK(choose_mask_set(io::read_image(dir / "grace.hdr"), 0.5).chosen == "high_freq");
  CHECK(choose_mask_set(io::read_image(dir / "pisa.hdr"), 0.5).chosen == "low_freq");
}

TEST_CASE("the auto mask-set measure does not depend on resolution and clears the threshold") {
  // Measured at a fixed 64x32 (area resampling, energy preserving), the decision is the same at
  // every working resolution; the default threshold 0.5 lies in the gap between the low
  // cluster (<= 0.36: Pisa, Uffizi, St Fagans, tiny_sky 0.30, synth studio, Ennis) and the high
  // one (>= 0.69: Rooitou park, Grace, synth sky, studio_small_03, a sun).
  // The source tree, lexically: tests/data itself need not exist in a clone.
  const std::filesystem::path src =
      std::filesystem::path(RELIGHT_TEST_DATA).parent_path().parent_path();
  const std::vector<std::filesystem::path> maps = {
      src / "captures/envmaps/rooitou_park_256.hdr",
      src / "captures/envmaps/st_fagans_interior_256.hdr",
      src / "captures/envmaps/studio_small_03_256.hdr", src / "pipelines/envmaps/tiny_sky.hdr"};
  for (const auto& f : maps) {
    REQUIRE(std::filesystem::exists(f));
    const Image m = io::read_image(f);
    const double at_source = bright_energy_fraction(m);
    CAPTURE(f.string());
    CAPTURE(at_source);
    CHECK(std::abs(at_source - 0.5) > 0.15);
    for (int w : {64, 128, 256, 512}) {
      const Image r = math::resample_latlong(m, w, w / 2);
      CHECK(bright_energy_fraction(r) == doctest::Approx(at_source).epsilon(0.01));
      CHECK(choose_mask_set(r, 0.5).chosen == choose_mask_set(m, 0.5).chosen);
    }
  }
  // At each map's own resolution the measure wandered: tiny_sky (16x8) gave 0.41 natively and
  // 0.298 / 0.301 at 128x64 / 256x128, across the old threshold 0.3.
  const Image sky = io::read_image(src / "pipelines/envmaps/tiny_sky.hdr");
  CHECK(bright_energy_fraction(sky, 0.01, 0) > 0.4);
  CHECK(choose_mask_set(math::resample_latlong(sky, 128, 64), 0.5).chosen == "low_freq");
}

// Overlap removal (thesis 5.4.3) with masks drawn wider than the windows (the low_freq mask
// sets): the full window's processed probe holds only the window's top half (full - half), and
// the half window's wide mask covers that light. Subtracting the half window's mask from the full
// window's left a strip with almost none of the full window's light, and units probe then divided
// the env map's energy in the strip by that almost-nothing (office_room weights 5.6 instead of
// ~0.5, relative RMSE 18-47 against truth on a 64x32 working resolution).
namespace overlap_cases {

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

}  // namespace overlap_cases

// The office-room weights in physical units: lighting_basis units probe (each mask's env-map
// energy over the condition's own probe energy in it) and the optimise stage's rescaling of
// eq. 5.12 (x_k |M_k|: disjoint masks are left alone, overlapping masks stop double counting).
namespace units_cases {

namespace {

constexpr int kW = 16, kH = 8;

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     fs::path(temporary_path_beside("relight_office_units_" + name).filename());
  fs::create_directories(p);
  return p;
}

Image filled(float background, int x0, int y0, int bw, int bh, std::array<float, 3> value) {
  Image m(kW, kH, 3, background);
  for (int y = y0; y < y0 + bh; ++y)
    for (int x = x0; x < x0 + bw; ++x)
      for (int c = 0; c < 3; ++c) m.at(x, y, c) = value[static_cast<std::size_t>(c)];
  return m;
}

Image mask_image(int x0, int y0, int bw, int bh) {
  Image m(kW, kH, 1, 0.0f);
  for (int y = y0; y < y0 + bh; ++y)
    for (int x = x0; x < x0 + bw; ++x) m.at(x, y) = 1.0f;
  return m;
}

StageIO stage_io(const fs::path& dir, const std::string& name, nlohmann::json params) {
  StageIO io;
  io.params = std::move(params);
  io.output_dir = dir / name;
  fs::create_directories(io.output_dir);
  return io;
}

}  // namespace

TEST_CASE("masks of any two conditions that overlap are made disjoint, with a warning") {
  // Issue 14: not only declared overlap_of pairs. Condition 0 (a lamp, columns 2-5) and
  // condition 1 (a window, columns 6-9) were drawn with masks that share columns 4-7; the
  // shared pixels go to the brighter processed probe, so each mask keeps its own light and a
  // constant env map is never counted twice (the weights in envmap units sum to the sphere).
  const fs::path dir = fresh_dir("any_overlap");
  const Image p0 = filled(0.01f, 2, 0, 4, kH, {1.0f, 1.0f, 1.0f});
  const Image p1 = filled(0.01f, 6, 0, 4, kH, {2.0f, 2.0f, 2.0f});
  const Image p2(kW, kH, 3, 0.05f);
  io::write_image(dir / "p0.exr", p0);
  io::write_image(dir / "p1.exr", p1);
  io::write_image(dir / "p2.exr", p2);
  io::write_image(dir / "env.exr", Image(kW, kH, 3, 1.0f));
  io::write_image(dir / "m0.png", mask_image(0, 0, 8, kH), {io::ExrPixelType::float32, 8});
  io::write_image(dir / "m1.png", mask_image(4, 0, 8, kH), {io::ExrPixelType::float32, 8});
  for (const std::string units : {"probe", "envmap"}) {
    CAPTURE(units);
    StageIO io = stage_io(dir, "basis_" + units,
                          {{"conditions", 3},
                           {"dark_index", 2},
                           {"mask_of", {0, 1}},
                           {"units", units},
                           {"condition_ids", {"lamp", "window", "dark"}},
                           {"rotations_deg", {0.0}}});
    io.inputs["envmap"] = {dir / "env.exr"};
    io.inputs["masks"] = {dir / "m0.png", dir / "m1.png"};
    io.inputs["probes"] = {dir / "p0.exr", dir / "p1.exr", dir / "p2.exr"};
    run_lighting_basis(io);
    const auto info = nlohmann::json::parse(read_file_text(io.output_dir / "basis.json"));
    const std::size_t total = static_cast<std::size_t>(kW) * kH;
    CHECK(info["pixels"][0].get<std::size_t>() + info["pixels"][1].get<std::size_t>() +
              info["pixels"][2].get<std::size_t>() ==
          total);
    REQUIRE(info["warnings"].size() == 1);
    const std::string warning = info["warnings"][0];
    CHECK(warning.find("'lamp' and 'window'") != std::string::npos);
    CHECK(warning.find(std::to_string(4 * kH) + " pixels") != std::string::npos);
    const MaskBasis b = read_masks(io.output_dir / "masks.rla");
    if (units == "probe") {
      // Columns 4-5 hold the lamp's light, 6-7 the window's: each keeps its own.
      CHECK(b.in(0, 5, 3));
      CHECK(!b.in(1, 5, 3));
      CHECK(b.in(1, 6, 3));
      CHECK(!b.in(0, 6, 3));
    } else {
      const Weights w = read_weights(io.output_dir / "weights.rla", io.output_dir / "weights.json");
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) sum += w.at(0, k, 0);
      CHECK(sum == doctest::Approx(4.0 * std::numbers::pi).epsilon(1e-6));
    }
  }
}

TEST_CASE("Voronoi cells basis: Gaussian integration (eq. 5.8) keeps a constant map's energy") {
  // Four lights, two per condition; eq. 5.8 weights each cell around its own light. A constant
  // map must give every condition its cells' solid angle (as point integration, eq. 5.7) at
  // any width; a map bright only near light 0 must give condition 0 more than eq. 5.7 does.
  const fs::path dir = fresh_dir("cells_gauss");
  const std::vector<math::Vec3> dirs = {
      {0, 0, 1}, {1, 0, 0}, {0, 0.6, -0.8}, {-0.8, -0.6, 0}};
  LightSet lights;
  lights.directions = dirs;
  lights.intensities.assign(dirs.size(), {1.0, 1.0, 1.0});
  write_light_set(dir / "directions.json", lights);
  write_light_owners(dir / "lights.json", {"manual", {0, 0, 1, 1}, {"a", "b"}, {1, 1, 1, 1}});
  write_cell_map(dir / "cells.rla", voronoi_cells(dirs, kW, kH));
  io::write_image(dir / "flat.exr", Image(kW, kH, 3, 1.0f));
  Image spot(kW, kH, 3, 0.0f);
  const auto px = math::latlong_pixel_from_direction(dirs[0], kW, kH);
  for (int c = 0; c < 3; ++c) spot.at(px.i, px.j, c) = 1.0f;
  for (int c = 0; c < 3; ++c) spot.at((px.i + 3) % kW, px.j, c) = 1.0f;
  io::write_image(dir / "spot.exr", spot);
  auto run = [&](const std::string& env, const std::string& integration, double sigma) {
    StageIO io = stage_io(dir, env + integration + std::to_string(sigma),
                          {{"conditions", 2},
                           {"units", "envmap"},
                           {"integration", integration},
                           {"sigma", sigma},
                           {"rotations_deg", {0.0, 45.0}}});
    io.inputs["envmap"] = {dir / (env + ".exr")};
    io.inputs["cells"] = {dir / "cells.rla"};
    io.inputs["lights"] = {dir / "lights.json"};
    io.inputs["directions"] = {dir / "directions.json"};
    run_lighting_basis(io);
    return read_weights(io.output_dir / "weights.rla", io.output_dir / "weights.json");
  };
  const Weights point = run("flat", "point", 5.0);
  for (double sigma : {0.5, 10.0, 90.0}) {
    const Weights g = run("flat", "gaussian_angular", sigma);
    for (int r = 0; r < 2; ++r)
      for (int k = 0; k < 2; ++k)
        CHECK(g.at(r, k, 1) == doctest::Approx(point.at(r, k, 1)).epsilon(1e-5));
  }
  CHECK(run("spot", "gaussian_angular", 10.0).at(0, 0, 0) > 1.5 * run("spot", "point", 5.0).at(0, 0, 0));
}

TEST_CASE("units probe: a weight is the env map's energy over the condition's probe energy") {
  const fs::path dir = fresh_dir("probe");
  // Condition 0 lit a block, condition 1 another, condition 2 is the dark room (uniform 0.1).
  const Image p0 = filled(0.0f, 1, 1, 4, 3, {2.0f, 4.0f, 8.0f});
  const Image p1 = filled(0.0f, 9, 4, 3, 3, {1.0f, 1.0f, 1.0f});
  const Image p2(kW, kH, 3, 0.1f);
  // The env map: 3x condition 0's light, 5x condition 1's, 7x the dark room's elsewhere.
  Image env(kW, kH, 3, 0.7f);
  for (std::size_t i = 0; i < env.data.size(); ++i) {
    if (p0.data[i] > 0) env.data[i] = 3.0f * p0.data[i];
    if (p1.data[i] > 0) env.data[i] = 5.0f * p1.data[i];
  }
  io::write_image(dir / "p0.exr", p0);
  io::write_image(dir / "p1.exr", p1);
  io::write_image(dir / "p2.exr", p2);
  io::write_image(dir / "env.exr", env);
  io::write_image(dir / "m0.png", mask_image(1, 1, 4, 3), {io::ExrPixelType::float32, 8});
  io::write_image(dir / "m1.png", mask_image(9, 4, 3, 3), {io::ExrPixelType::float32, 8});
  auto run = [&](const std::string& units) {
    StageIO io = stage_io(dir, "basis_" + units,
                          {{"conditions", 3},
                           {"dark_index", 2},
                           {"mask_of", {0, 1}},
                           {"units", units},
                           {"rotations_deg", {0.0}}});
    io.inputs["envmap"] = {dir / "env.exr"};
    io.inputs["masks"] = {dir / "m0.png", dir / "m1.png"};
    io.inputs["probes"] = {dir / "p0.exr", dir / "p1.exr", dir / "p2.exr"};
    run_lighting_basis(io);
    return io.output_dir;
  };
  const fs::path out = run("probe");
  const Weights w = read_weights(out / "weights.rla", out / "weights.json");
  REQUIRE(w.lights == 3);
  const double want[3] = {3.0, 5.0, 7.0};
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 3; ++c) CHECK(w.at(0, k, c) == doctest::Approx(want[k]).epsilon(1e-5));
  const auto info = nlohmann::json::parse(read_file_text(out / "basis.json"));
  CHECK(info["units"] == "probe");
  // units envmap is eq. 5.9 as written: radiance x sr, not a ratio.
  const fs::path raw = run("envmap");
  const Weights we = read_weights(raw / "weights.rla", raw / "weights.json");
  CHECK(we.at(0, 0, 2) > 10 * w.at(0, 0, 2));

  // Eq. 5.12 (objective thesis) on disjoint masks changes nothing (factor 1), in both spaces.
  for (const char* space : {"original", "pca"}) {
    StageIO io =
        stage_io(dir, std::string("opt_") + space, {{"space", space}, {"objective", "thesis"}});
    io.inputs["envmap"] = {out / "envmap.exr"};
    io.inputs["weights"] = {out / "weights.rla"};
    io.inputs["angles"] = {out / "weights.json"};
    io.inputs["masks"] = {out / "masks.rla"};
    run_optimise(io);
    const Weights o = read_weights(io.output("weights.rla"), io.output("weights.json"));
    INFO(space);
    // PCA space (eq. 2.9) drops what the principal components do not span, so only the
    // original space must give the identity; PCA's weights must be finite and non-negative.
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        CHECK(std::isfinite(o.at(0, k, c)));
        CHECK(o.at(0, k, c) >= 0.0);
        if (std::string(space) == "original")
          CHECK(o.at(0, k, c) == doctest::Approx(w.at(0, k, c)).epsilon(1e-4));
      }
  }
  // The default objective (irradiance of the probes' light) reads the probes, starts at x = 1
  // and never ends above its value there; without the probes it says what it needs.
  {
    StageIO io = stage_io(dir, "opt_irradiance", nlohmann::json::object());
    io.inputs["envmap"] = {out / "envmap.exr"};
    io.inputs["weights"] = {out / "weights.rla"};
    io.inputs["angles"] = {out / "weights.json"};
    io.inputs["masks"] = {out / "masks.rla"};
    CHECK_THROWS_WITH_AS(run_optimise(io), doctest::Contains("objective 'irradiance' needs"),
                         UserError);
    io.inputs["probes"] = {dir / "p0.exr", dir / "p1.exr", dir / "p2.exr"};
    run_optimise(io);
    const auto rep = nlohmann::json::parse(read_file_text(io.output("optimise.json")));
    REQUIRE(rep.size() == 1);
    CHECK(rep[0]["objective_name"] == "irradiance");
    CHECK(rep[0]["objective"].get<double>() <= rep[0]["objective_at_start"].get<double>());
    const Weights o = read_weights(io.output("weights.rla"), io.output("weights.json"));
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        CHECK(std::isfinite(o.at(0, k, c)));
        CHECK(o.at(0, k, c) >= 0.0);
      }
  }
  // Rotations of 0 and 2 pi give the same weights; a one-pixel 1e6 sun stays finite.
  {
    Image sun = env;
    for (int c = 0; c < 3; ++c) sun.at(7, 2, c) = 1e6f;
    io::write_image(dir / "sun.exr", sun);
    StageIO io = stage_io(dir, "basis_sun",
                          {{"conditions", 3},
                           {"dark_index", 2},
                           {"mask_of", {0, 1}},
                           {"units", "probe"},
                           {"rotations_deg", {0.0, 360.0}}});
    io.inputs["envmap"] = {dir / "sun.exr"};
    io.inputs["masks"] = {dir / "m0.png", dir / "m1.png"};
    io.inputs["probes"] = {dir / "p0.exr", dir / "p1.exr", dir / "p2.exr"};
    run_lighting_basis(io);
    const Weights ws = read_weights(io.output("weights.rla"), io.output("weights.json"));
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        CHECK(std::isfinite(ws.at(0, k, c)));
        CHECK(ws.at(1, k, c) == doctest::Approx(ws.at(0, k, c)).epsilon(1e-5));
      }
    CHECK(ws.at(0, 2, 0) > 1000.0);  // the sun is in the dark room's residual mask
  }
  // A condition whose probe holds no light in its mask gets weight 0, named in basis.json.
  io::write_image(dir / "p1.exr", Image(kW, kH, 3, 0.0f));
  const fs::path dark = run("probe");
  const Weights wd = read_weights(dark / "weights.rla", dark / "weights.json");
  for (int c = 0; c < 3; ++c) CHECK(wd.at(0, 1, c) == 0.0);
  const auto di = nlohmann::json::parse(read_file_text(dark / "basis.json"));
  CHECK(di["unlit_conditions"] == nlohmann::json::array({1}));
  // No light in any probe: nothing can be relit, and the stage says so.
  const Image black(kW, kH, 3, 0.0f);
  for (const char* f : {"p0.exr", "p1.exr", "p2.exr"}) io::write_image(dir / f, black);
  CHECK_THROWS_WITH_AS(run("probe"), doctest::Contains("cannot be relit"), UserError);
  fs::remove_all(dir);
}

TEST_CASE("eq. 5.12 with overlapping masks: the rescaled optimisation stops double counting") {
  // Two masks on the same rows overlap in 4 of their 8 columns; the map is uniform on the 12
  // columns they cover. Without optimisation the overlap's energy is counted twice.
  const int w = 16, h = 8;
  std::vector<std::vector<std::uint8_t>> masks(2, std::vector<std::uint8_t>(w * h, 0));
  for (int y = 3; y < 5; ++y)
    for (int x = 0; x < 8; ++x) {
      masks[0][static_cast<std::size_t>(y * w + x)] = 1;
      masks[1][static_cast<std::size_t>(y * w + x + 4)] = 1;
    }
  const MaskBasis b = make_mask_basis(masks, w, h, -1);
  std::vector<float> member(b.member.begin(), b.member.end());
  Image env(w, h, 3, 0.0f);
  for (int y = 3; y < 5; ++y)
    for (int x = 0; x < 12; ++x)
      for (int c = 0; c < 3; ++c) env.at(x, y, c) = 1.0f;
  const auto alpha = integrate_masks(env, b);
  const auto solid = math::latlong_row_solid_angles(w, h);
  const double truth = 12.0 * (solid[3] + solid[4]);
  const double unoptimised = alpha[0] + alpha[3];
  CHECK(unoptimised == doctest::Approx(16.0 / 12.0 * truth));
  for (OptimiseSpace space : {OptimiseSpace::original}) {
    OptimiseOptions o;
    o.space = space;
    const auto r =
        solve_box_least_squares(problem_in_space(mask_problem(member, 2, env, alpha), space, 0), o);
    const double kept = r.x[0] * static_cast<double>(b.pixels(0)) * alpha[0] +
                        r.x[1] * static_cast<double>(b.pixels(1)) * alpha[3];
    INFO("kept " << kept << " truth " << truth);
    CHECK(std::abs(kept - truth) < 0.5 * std::abs(unoptimised - truth));
  }
}

}  // namespace units_cases
