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
  CHECK(choose_mask_set(io::read_image(dir / "grace.hdr"), 0.3).chosen == "high_freq");
  CHECK(choose_mask_set(io::read_image(dir / "pisa.hdr"), 0.3).chosen == "low_freq");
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
