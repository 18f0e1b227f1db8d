// The optimisation of the projection (eq. 5.12, 2.9).
#include "stages/optimise.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include "base/error.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/lighting_basis_masks.h"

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

TEST_CASE("a box bound holds, nnls refuses an upper bound") {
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

TEST_CASE("reconstruction problem: x scales the weighted probes, x = 1 when they already match") {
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
