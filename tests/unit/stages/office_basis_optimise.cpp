// Masks and the residual mask (5.6, table 5.5), the auto mask-set choice, integration per mask
// (eq. 5.9) and the optimisation of the projection (eq. 5.12, 2.9).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include "base/error.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/lighting_basis_masks.h"
#include "stages/optimise.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

namespace {

bool finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// A lat-long map that is `value` inside the rectangle and 0 elsewhere.
Image block(int w, int h, int x0, int y0, int bw, int bh, std::array<float, 3> value) {
  Image m(w, h, 3, 0.0f);
  for (int y = y0; y < y0 + bh; ++y)
    for (int x = x0; x < x0 + bw; ++x)
      for (int c = 0; c < 3; ++c) m.at(x, y, c) = value[static_cast<std::size_t>(c)];
  return m;
}

}  // namespace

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

TEST_CASE("probe basis: NNLS recovers an env map made of the probes, NLopt agrees") {
  const int w = 32, h = 16;
  const std::vector<Image> probes = {block(w, h, 2, 3, 4, 3, {1, 1, 1}),
                                     block(w, h, 12, 6, 6, 4, {0.5f, 0.6f, 0.7f}),
                                     block(w, h, 20, 2, 3, 8, {2, 1, 0.5f})};
  Image env(w, h, 3, 0.0f);
  for (std::size_t i = 0; i < env.data.size(); ++i)
    env.data[i] = 2.0f * probes[0].data[i] + 0.25f * probes[2].data[i];
  for (int c = 0; c < 3; ++c) {
    const QuadraticProblem q = probe_problem(probes, env, c);
    for (OptimiseSolver s : {OptimiseSolver::nnls, OptimiseSolver::lbfgs, OptimiseSolver::mma}) {
      OptimiseOptions o;
      o.solver = s;
      o.ridge = 0.0;
      const OptimiseResult r = solve_box_least_squares(q, o);
      CHECK(r.x[0] == doctest::Approx(2.0).epsilon(1e-5));
      CHECK(r.x[1] == doctest::Approx(0.0).epsilon(1e-5));
      CHECK(r.x[2] == doctest::Approx(0.25).epsilon(1e-5));
      CHECK(std::abs(r.objective) < 1e-8 * q.c);
    }
  }
}

TEST_CASE("a box bound holds; nnls refuses an upper bound") {
  QuadraticProblem q{2, {1, 0, 0, 1}, {3, -1}, 10};  // unconstrained optimum (3, -1)
  OptimiseOptions o;
  o.solver = OptimiseSolver::lbfgs;
  o.upper = 2.0;
  const auto r = solve_box_least_squares(q, o);
  CHECK(r.x[0] == doctest::Approx(2.0));
  CHECK(r.x[1] == doctest::Approx(0.0));
  o.solver = OptimiseSolver::nnls;
  CHECK_THROWS_WITH_AS(solve_box_least_squares(q, o), doctest::Contains("upper bound"), UserError);
}

TEST_CASE("rank-deficient basis (two identical conditions): finite, shared, in both spaces") {
  const int w = 16, h = 8;
  const Image p = block(w, h, 1, 1, 4, 3, {1, 1, 1});
  const std::vector<Image> probes = {p, p, block(w, h, 9, 4, 3, 3, {1, 1, 1})};
  Image env(w, h, 3, 0.0f);
  for (std::size_t i = 0; i < env.data.size(); ++i)
    env.data[i] = 3.0f * p.data[i] + probes[2].data[i];
  for (OptimiseSpace space : {OptimiseSpace::original, OptimiseSpace::pca})
    for (OptimiseSolver s : {OptimiseSolver::nnls, OptimiseSolver::lbfgs, OptimiseSolver::mma}) {
      OptimiseOptions o;
      o.solver = s;
      o.space = space;
      const auto q = problem_in_space(probe_problem(probes, env, 0), space, 0);
      const auto r = solve_box_least_squares(q, o);
      CHECK(finite(r.x));
      if (space == OptimiseSpace::original) {
        CHECK(r.x[0] + r.x[1] == doctest::Approx(3.0).epsilon(1e-4));
        CHECK(r.x[0] == doctest::Approx(r.x[1]).epsilon(1e-3));
        CHECK(r.x[2] == doctest::Approx(1.0).epsilon(1e-4));
      }
    }
}

TEST_CASE("all-black env map and one-pixel masks: zero or finite weights, never NaN") {
  const int w = 16, h = 8;
  std::vector<std::vector<std::uint8_t>> masks(3, std::vector<std::uint8_t>(w * h, 0));
  masks[0][5] = 1;
  masks[1][70] = 1;
  const MaskBasis b = make_mask_basis(masks, w, h, 2);
  std::vector<float> member(b.member.begin(), b.member.end());
  const Image black(w, h, 3, 0.0f);
  const auto wb = integrate_masks(black, b);
  for (OptimiseSolver s : {OptimiseSolver::nnls, OptimiseSolver::lbfgs}) {
    OptimiseOptions o;
    o.solver = s;
    const auto r = solve_box_least_squares(mask_problem(member, 3, black, wb), o);
    CHECK(finite(r.x));
    for (double x : r.x) CHECK(x == 0.0);
  }
  Image sky(w, h, 3, 0.5f);
  for (int c = 0; c < 3; ++c) sky.at(5, 0, c) = 1e6f;  // a sun in the one-pixel mask
  const auto ws = integrate_masks(sky, b);
  const auto r = solve_box_least_squares(mask_problem(member, 3, sky, ws), {});
  CHECK(finite(r.x));
}

TEST_CASE("eq. 5.12 with disjoint masks has the closed form x_k = 1 / |mask k|") {
  // Minimising sum over mask k of (alpha_k x_k - I_p Omega_p)^2 with alpha_k = sum I_p Omega_p
  // gives x_k = sum(I Omega) / (|M_k| alpha_k) = 1 / |M_k|.
  const int w = 16, h = 8;
  std::vector<std::vector<std::uint8_t>> masks(2, std::vector<std::uint8_t>(w * h, 0));
  for (int i = 0; i < 6; ++i) masks[0][static_cast<std::size_t>(2 * w + i)] = 1;
  masks[1].assign(w * h, 1);
  const MaskBasis b = make_mask_basis(masks, w, h, 1);
  std::vector<float> member(b.member.begin(), b.member.end());
  Image env(w, h, 3, 0.0f);
  for (std::size_t i = 0; i < env.data.size(); ++i)
    env.data[i] = 0.1f + 0.01f * static_cast<float>(i % 13);
  const auto wk = integrate_masks(env, b);
  for (OptimiseSolver s : {OptimiseSolver::nnls, OptimiseSolver::lbfgs, OptimiseSolver::mma}) {
    OptimiseOptions o;
    o.solver = s;
    o.ridge = 0.0;
    const auto r = solve_box_least_squares(mask_problem(member, 2, env, wk), o);
    CHECK(r.x[0] == doctest::Approx(1.0 / 6).epsilon(1e-6));
    CHECK(r.x[1] == doctest::Approx(1.0 / (w * h - 6)).epsilon(1e-6));
  }
}

TEST_CASE("rotations of 0 and 2 pi give the same optimised weights") {
  const int w = 32, h = 16;
  const std::vector<Image> probes = {block(w, h, 2, 3, 4, 3, {1, 1, 1}),
                                     block(w, h, 12, 6, 6, 4, {1, 1, 1})};
  Image env = block(w, h, 0, 0, 32, 8, {0.3f, 0.3f, 0.3f});
  const Image turned = math::rotate_latlong_y(env, 2 * std::numbers::pi);
  const auto a = solve_box_least_squares(probe_problem(probes, env, 1), {});
  const auto b = solve_box_least_squares(probe_problem(probes, turned, 1), {});
  for (std::size_t k = 0; k < a.x.size(); ++k)
    CHECK(a.x[k] == doctest::Approx(b.x[k]).epsilon(1e-6));
}

TEST_CASE("irradiance features: a map 1 + y gives E(n) = pi + 2 pi / 3 n.y at the seen normals") {
  // Ramamoorthi-Hanrahan: the irradiance of L = 1 + w.y is exactly pi + (2 pi / 3) n.y (bands
  // 0 and 1 only), so the visible features are sqrt(n.z dOmega) E(n) on the 32 x 16 grid.
  const int w = 256, h = 128;
  Image env(w, h, 3, 0.0f);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      for (int c = 0; c < 3; ++c)
        env.at(i, j, c) = static_cast<float>(1.0 + math::latlong_pixel_direction(i, j, w, h).y);
  const auto f = light_features(env, MaskObjective::irradiance);
  const auto solid = math::latlong_row_solid_angles(32, 16);
  std::vector<double> expected;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 32; ++i) {
      const math::Vec3 n = math::latlong_pixel_direction(i, j, 32, 16);
      if (n.z > 0.0)
        expected.push_back(std::sqrt(n.z * solid[static_cast<std::size_t>(j)]) *
                           (std::numbers::pi + 2.0 * std::numbers::pi / 3.0 * n.y));
    }
  REQUIRE(f.size() == 3 * expected.size());
  for (int c = 0; c < 3; ++c)
    for (std::size_t q = 0; q < expected.size(); ++q)
      CHECK(f[c * expected.size() + q] == doctest::Approx(expected[q]).epsilon(2e-3));
  // All normals: the nine coefficients; L2 norm^2 = integral of E^2 over the sphere
  // = pi^2 4 pi + (2 pi / 3)^2 4 pi / 3 per channel.
  const auto s = light_features(env, MaskObjective::irradiance, IrradianceNormals::sphere);
  REQUIRE(s.size() == 27);
  double norm2 = 0.0;
  for (int b = 0; b < 9; ++b)
    norm2 += s[static_cast<std::size_t>(b)] * s[static_cast<std::size_t>(b)];
  const double pi = std::numbers::pi;
  CHECK(norm2 == doctest::Approx(pi * pi * 4 * pi + 4 * pi * pi / 9 * 4 * pi / 3).epsilon(2e-3));
  CHECK_THROWS_AS(light_features(env, MaskObjective::thesis), UserError);
}

TEST_CASE("reconstruction problem: x scales the weighted probes; x = 1 when they already match") {
  const int w = 64, h = 32;
  const std::vector<Image> probes = {block(w, h, 4, 6, 8, 5, {1, 1, 1}),
                                     block(w, h, 30, 10, 6, 6, {0.5f, 0.6f, 0.7f}),
                                     block(w, h, 48, 3, 5, 10, {2, 1, 0.5f})};
  const std::vector<double> wts = {0.5, 0.6, 0.7, 2.0, 1.0, 1.5, 0.3, 0.3, 0.3};
  for (MaskObjective obj : {MaskObjective::irradiance, MaskObjective::radiance}) {
    std::vector<std::vector<double>> pf;
    for (const Image& p : probes) pf.push_back(light_features(p, obj));
    for (double scale : {1.0, 3.0}) {
      // env = scale * sum_k w_k P_k (per channel): the exact answer is x = scale.
      Image env(w, h, 3, 0.0f);
      for (std::size_t k = 0; k < probes.size(); ++k)
        for (std::size_t q = 0; q < env.data.size(); ++q)
          env.data[q] += static_cast<float>(scale * wts[k * 3 + q % 3] * probes[k].data[q]);
      const QuadraticProblem q = reconstruction_problem(pf, light_features(env, obj), wts);
      for (OptimiseSolver s : {OptimiseSolver::nnls, OptimiseSolver::lbfgs, OptimiseSolver::mma}) {
        OptimiseOptions o;
        o.solver = s;
        o.ridge = 0.0;
        o.start.assign(3, 1.0);
        const auto r = solve_box_least_squares(q, o);
        for (double x : r.x) CHECK(x == doctest::Approx(scale).epsilon(1e-4));
        CHECK(r.objective <= q.value(o.start));
      }
    }
  }
}

TEST_CASE("a solve with a start never ends above the start, even when stopped early") {
  // An ill-conditioned quadratic that NLopt cannot finish in 2 evaluations.
  QuadraticProblem q{3, {4, 3.9, 0, 3.9, 4, 0, 0, 0, 1e-6}, {2, 2.1, 1e-6}, 10};
  for (OptimiseSolver s : {OptimiseSolver::nnls, OptimiseSolver::lbfgs, OptimiseSolver::mma}) {
    OptimiseOptions o;
    o.solver = s;
    o.max_evaluations = 2;
    o.start = {0.3, 0.2, 1.0};
    const auto r = solve_box_least_squares(q, o);
    CHECK(finite(r.x));
    CHECK(r.objective <= q.value(o.start));
    CHECK(r.objective == doctest::Approx(q.value(r.x)));
  }
  OptimiseOptions bad;
  bad.start = {1.0};
  CHECK_THROWS_WITH_AS(solve_box_least_squares(q, bad), doctest::Contains("start"), UserError);
}
