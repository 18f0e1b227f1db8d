// The office-room weights in physical units: lighting_basis units probe (each mask's env-map
// energy over the condition's own probe energy in it) and the optimise stage's rescaling of
// eq. 5.12 (x_k |M_k|: disjoint masks are left alone, overlapping masks stop double counting).
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "base/error.h"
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
    io.inputs["weights"] = {out / "weights.rla", out / "weights.json"};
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
    io.inputs["weights"] = {out / "weights.rla", out / "weights.json"};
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
