// Near lights (issue 18 item 4) through the integrate and fit code: a synthetic Lambertian
// plane lit by point lights at twice the object's size, written here in closed form (its own
// directions, distances and solid angles, no pipeline code), relit under an env map with the
// Voronoi weights (integrate_weights_near + relight_frames) and with the fitted Lambertian and
// PTM bases, against the analytic truth albedo / pi * integral L max(0, n . w) dw. Near
// handling must be within its tolerance and clearly better than treating the same lights as
// distant (directions from the reference point, no falloff). Then the extremes: a light very
// close to the surface, a light in the plane, a pixel exactly at a light, one light.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "base/error.h"
#include "math/lambertian.h"
#include "math/light_basis.h"
#include "math/near_light.h"
#include "stage_test_helpers.h"
#include "stages/basis_fit.h"
#include "stages/integrate.h"
#include "stages/light_directions.h"
#include "stages/relight.h"

using namespace relight;
using math::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSize = 24;          // image kSize x kSize
constexpr double kViewWidth = 2.0;  // the plane's visible width: object size 2
constexpr double kDistance = 4.0;   // lights at 2x the object's size from its centre

/// The test's own pixel position (plane z = 0, y up, top row first).
Vec3 pixel_position(int i, int j) {
  const double s = kViewWidth / kSize;
  return {(i + 0.5 - kSize / 2.0) * s, (kSize / 2.0 - j - 0.5) * s, 0.0};
}

double albedo(int i, int j, int c) {
  return 0.25 + 0.15 * c + 0.3 * (((i / 4) + (j / 4)) % 2) + 0.01 * i;
}

struct NearCapture {
  artifacts::LightSet near;  ///< with positions
  artifacts::LightSet far;   ///< the same lights as directions from the reference point
  artifacts::Stack stack;
};

/// Point lights of irradiance I_i at the reference point (0, 0, 0) on a Lambertian plane of
/// normal +z: radiance albedo / pi * max(0, n . l) * I_i * (r_ref / r)^2.
NearCapture make_capture(const std::vector<Vec3>& positions,
                         const std::vector<std::array<double, 3>>& intensity) {
  const int n = static_cast<int>(positions.size());
  NearCapture cap;
  math::NearLights nl;
  nl.positions = positions;
  nl.geometry.view_width = kViewWidth;
  REQUIRE(math::near_reference(nl).empty());
  cap.near.directions = nl.reference_directions;
  cap.near.intensities = intensity;
  cap.near.near = nl;
  cap.far.directions = nl.reference_directions;
  cap.far.intensities = intensity;
  cap.stack = artifacts::Stack::in_memory(n, kSize, kSize, io::DType::f32);
  const std::size_t p = static_cast<std::size_t>(kSize) * kSize;
  std::vector<float> planar(3 * p);
  for (int l = 0; l < n; ++l) {
    const Vec3 L = positions[static_cast<std::size_t>(l)];
    const double r_ref = math::length(L);
    for (int j = 0; j < kSize; ++j)
      for (int i = 0; i < kSize; ++i) {
        const Vec3 x = pixel_position(i, j);
        const Vec3 d{L.x - x.x, L.y - x.y, L.z - x.z};
        // A pixel exactly at a light sees it from nowhere: 0 (the capture stays finite).
        const double r = std::max(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z), 1e-9);
        const double cos_n = d.z / r;
        for (int c = 0; c < 3; ++c)
          planar[c * p + static_cast<std::size_t>(j) * kSize + i] = static_cast<float>(
              albedo(i, j, c) / kPi * std::max(0.0, cos_n) * intensity[static_cast<std::size_t>(l)][c] *
              (r_ref * r_ref) / std::max(r * r, 1e-6));
      }
    cap.stack.set_planar(l, planar.data());
  }
  return cap;
}

/// The test's own integral of the lat-long map: sum L(w) max(0, w . z) dOmega per channel, with
/// pixel (u, v) centred at theta = pi (v + 0.5) / H, phi = 2 pi (u + 0.5) / W - pi (DESIGN).
std::array<double, 3> irradiance_of_plane(const Image& env) {
  std::array<double, 3> e{0, 0, 0};
  const int w = env.width, h = env.height;
  for (int v = 0; v < h; ++v) {
    const double t0 = kPi * v / h, t1 = kPi * (v + 1) / h, t = kPi * (v + 0.5) / h;
    const double sr = (std::cos(t0) - std::cos(t1)) * 2.0 * kPi / w;
    for (int u = 0; u < w; ++u) {
      const double phi = 2.0 * kPi * (u + 0.5) / w - kPi;
      const double z = std::sin(t) * std::cos(phi);
      for (int c = 0; c < 3; ++c) e[static_cast<std::size_t>(c)] += env.at(u, v, c) * std::max(0.0, z) * sr;
    }
  }
  return e;
}

/// Relative RMSE of planar frame `f` (3P) against the truth albedo / pi * E.
double relative_rmse(const std::vector<float>& f, const std::array<double, 3>& e) {
  const std::size_t p = static_cast<std::size_t>(kSize) * kSize;
  double num = 0, den = 0;
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < kSize; ++j)
      for (int i = 0; i < kSize; ++i) {
        const double t = albedo(i, j, c) / kPi * e[static_cast<std::size_t>(c)];
        const double d = f[c * p + static_cast<std::size_t>(j) * kSize + i] - t;
        num += d * d;
        den += t * t;
      }
  return std::sqrt(num / den);
}

std::vector<float> voronoi_relit(const artifacts::LightSet& lights, const artifacts::Stack& stack,
                                 const Image& env) {
  stages::IntegrateOptions o;
  const artifacts::Weights w =
      lights.near ? stages::integrate_weights_near(env, lights, {0.0}, o, 6)
                  : stages::integrate_weights(env, lights, {0.0}, o);
  stages::RelightOptions ro;
  ro.normalise = stages::Normalisation::none;
  const stages::FrameWeights fw = stages::frame_weights(w, ro);
  std::vector<float> out;
  const artifacts::StackView v = stack.view();
  stages::relight_frames(v, fw, stages::default_block_bytes(v), [&](int, int count, const float* f) {
    REQUIRE(count == 1);
    out.assign(f, f + v.row_elements());
  });
  return out;
}

/// Relit from fitted coefficients by the test's own integration of the model over the map.
template <typename Model>
std::vector<float> fitted_relit(const artifacts::Stack& coeffs, int terms, const Image& env,
                                const Model& value) {
  const std::size_t p = static_cast<std::size_t>(kSize) * kSize;
  std::vector<float> out(3 * p, 0.0f);
  const artifacts::StackView v = coeffs.view();
  const int w = env.width, h = env.height;
  std::vector<double> c(static_cast<std::size_t>(terms) * 3);
  for (std::size_t q = 0; q < p; ++q) {
    for (int t = 0; t < terms; ++t)
      for (int ch = 0; ch < 3; ++ch) c[static_cast<std::size_t>(t) * 3 + ch] = v.f32[(static_cast<std::size_t>(t) * 3 + ch) * p + q];
    for (int vv = 0; vv < h; ++vv) {
      const double t0 = kPi * vv / h, t1 = kPi * (vv + 1) / h, th = kPi * (vv + 0.5) / h;
      const double sr = (std::cos(t0) - std::cos(t1)) * 2.0 * kPi / w;
      for (int u = 0; u < w; ++u) {
        const double phi = 2.0 * kPi * (u + 0.5) / w - kPi;
        const Vec3 d{std::sin(th) * std::sin(phi), std::cos(th), std::sin(th) * std::cos(phi)};
        if (d.z <= 0) continue;  // the plane sees its front hemisphere only
        for (int ch = 0; ch < 3; ++ch)
          out[ch * p + q] += static_cast<float>(env.at(u, vv, ch) * value(c.data(), ch, d) * sr);
      }
    }
  }
  return out;
}

bool all_finite(const artifacts::Stack& s) {
  const artifacts::StackView v = s.view();
  for (std::size_t k = 0; k < static_cast<std::size_t>(v.images) * v.row_elements(); ++k)
    if (!std::isfinite(v.f32[k])) return false;
  return true;
}

}  // namespace

TEST_CASE("near lights: a Lambertian plane under point lights at 2x its size, against truth") {
  std::vector<Vec3> positions;
  std::vector<std::array<double, 3>> intensity;
  int k = 0;
  for (const Vec3& d : ls_test::fibonacci_directions(160)) {
    positions.push_back(kDistance * d);
    intensity.push_back({0.9 + 0.002 * k, 1.0, 1.1 - 0.001 * k});
    ++k;
  }
  const NearCapture cap = make_capture(positions, intensity);
  const Image env = ls_test::smooth_env(64, 32);
  const auto e = irradiance_of_plane(env);

  // Voronoi weights (integrate).
  const double voronoi_near = relative_rmse(voronoi_relit(cap.near, cap.stack, env), e);
  const double voronoi_far = relative_rmse(voronoi_relit(cap.far, cap.stack, env), e);
  std::printf("near lights, voronoi: relative RMSE near %.4f, as far %.4f\n", voronoi_near,
              voronoi_far);
  CHECK(voronoi_near < 0.01);
  CHECK(voronoi_far > 3.0 * voronoi_near);

  // The fits, on the lights in front of the plane (a light stage for a flat object).
  std::vector<Vec3> front;
  std::vector<std::array<double, 3>> front_i;
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (positions[i].z > 0.5) {
      front.push_back(positions[i]);
      front_i.push_back(intensity[i]);
    }
  const NearCapture fcap = make_capture(front, front_i);
  const artifacts::StackView fv = fcap.stack.view();

  // Fitted Lambertian (fit_lambertian's fit), relit by integrating the fitted model.
  math::LambertianFitOptions lo;
  auto lambert = [](const double* c, int ch, Vec3 d) { return math::lambertian_value(c, ch, d); };
  const double lam_near = relative_rmse(
      fitted_relit(stages::fit_lambertian_basis(fv, fcap.near, lo), 4, env, lambert), e);
  const double lam_far = relative_rmse(
      fitted_relit(stages::fit_lambertian_basis(fv, fcap.far, lo), 4, env, lambert), e);
  std::printf("near lights, lambertian fit (%zu front lights): relative RMSE near %.4f, as far "
              "%.4f\n",
              front.size(), lam_near, lam_far);
  CHECK(lam_near < 0.005);
  CHECK(lam_far > 3.0 * lam_near);

  // PTM (fit_linear_basis).
  math::LightBasis ptm;
  ptm.model = math::BasisModel::ptm;
  auto ptm_value = [&](const double* c, int ch, Vec3 d) {
    double b[6];
    ptm.eval(d, b);
    double s = 0;
    for (int t = 0; t < 6; ++t) s += c[t * 3 + ch] * b[t];
    return s;
  };
  const double ptm_near = relative_rmse(
      fitted_relit(stages::fit_linear_basis(fv, fcap.near, ptm, 1e-3, "ptm"), 6, env, ptm_value), e);
  const double ptm_far = relative_rmse(
      fitted_relit(stages::fit_linear_basis(fv, fcap.far, ptm, 1e-3, "ptm"), 6, env, ptm_value), e);
  std::printf("near lights, ptm fit (%zu front lights): relative RMSE near %.4f, as far %.4f\n",
              front.size(), ptm_near, ptm_far);
  CHECK(ptm_near < 0.05);
  CHECK(ptm_far > 2.0 * ptm_near);
}

TEST_CASE("near lights: extremes stay finite in integrate, relight and every fit") {
  // A light 1e-3 above the surface, one in the plane (z = 0), one exactly at pixel (5, 7)'s
  // position, and ordinary ones; then a single light.
  const Vec3 at_pixel = pixel_position(5, 7);
  std::vector<Vec3> positions = {{0.2, 0.1, 1e-3}, {1.5, 0.3, 0.0}, at_pixel,
                                 {0, 0, 3},        {2, 2, 2},       {-2, 1, 2},
                                 {1, -2, 2},       {-1, -1, 3},     {0, 2.5, 1}};
  std::vector<std::array<double, 3>> intensity(positions.size(), {1.0, 1.0, 1.0});
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      positions = {{0.5, 0.5, 2}};
      intensity = {{1.0, 1.0, 1.0}};
    }
    CAPTURE(pass);
    const NearCapture cap = make_capture(positions, intensity);
    REQUIRE(all_finite(cap.stack));
    const Image env = ls_test::smooth_env(32, 16);
    for (float x : voronoi_relit(cap.near, cap.stack, env)) REQUIRE(std::isfinite(x));
    const artifacts::StackView v = cap.stack.view();
    CHECK(all_finite(stages::fit_lambertian_basis(v, cap.near, {})));
    if (pass == 0) {
      math::LightBasis b;
      b.model = math::BasisModel::ptm;
      CHECK(all_finite(stages::fit_linear_basis(v, cap.near, b, 1e-3, "ptm")));
      b.model = math::BasisModel::hsh;
      b.order = 1;
      CHECK(all_finite(stages::fit_linear_basis(v, cap.near, b, 1e-3, "hsh")));
      b.model = math::BasisModel::rbf;
      b.centres = cap.near.directions;
      b.sigma = 0.5;
      CHECK(all_finite(stages::fit_linear_basis(v, cap.near, b, 1e-3, "rbf")));
    }
  }
}

TEST_CASE("near lights: directions.json keeps positions and geometry, far sets unchanged") {
  math::NearLights nl;
  nl.positions = {{0, 0, 3}, {1, 2, 2}};
  nl.geometry.view_width = 1.5;
  nl.geometry.centre_x = 0.1;
  nl.geometry.point = {0, 0, 0.2};
  REQUIRE(math::near_reference(nl).empty());
  artifacts::LightSet s = ls_test::light_set(nl.reference_directions);
  const std::string far_text = artifacts::light_set_to_json(s).dump();
  CHECK(far_text.find("near") == std::string::npos);
  s.near = nl;
  const artifacts::LightSet back = artifacts::light_set_from_json(artifacts::light_set_to_json(s), "t");
  REQUIRE(back.near);
  CHECK(back.near->positions[1].y == 2.0);
  CHECK(back.near->geometry.view_width == 1.5);
  CHECK(back.near->geometry.centre_x == doctest::Approx(0.1));
  CHECK(back.near->reference_distances[0] == doctest::Approx(std::sqrt(0.01 + 2.8 * 2.8)));
}

TEST_CASE("near lights: the positions file and geometry, with errors naming the file and line") {
  const nlohmann::json g = {{"view_width", 2.0},
                            {"centre", {0.0, 0.0}},
                            {"plane", {{"point", {0.0, 0.0, 0.5}}, {"normal", {0.0, 0.0, 1.0}}}}};
  const math::NearLights nl = stages::near_lights_from("2\n0 0 3\n0 3 4.5\n", "pos.txt", g, 2);
  REQUIRE(nl.positions.size() == 2);
  CHECK(nl.reference_distances[0] == doctest::Approx(2.5));
  CHECK(nl.reference_directions[1].y == doctest::Approx(0.6));
  CHECK(nl.reference_directions[1].z == doctest::Approx(0.8));
  CHECK_THROWS_WITH_AS(stages::near_lights_from("2\n0 0 3\n1 2\n", "pos.txt", g),
                       doctest::Contains("pos.txt:3: expected three numbers"), UserError);
  CHECK_THROWS_WITH_AS(stages::near_lights_from("0 0 3\n0 0 0.5\n", "pos.txt", g),
                       doctest::Contains("pos.txt: light 1 is at the reference point"),
                       UserError);
  CHECK_THROWS_WITH_AS(stages::near_lights_from("0 0 3\n", "pos.txt", g, 2),
                       doctest::Contains("expected 2 light positions"), UserError);
  nlohmann::json edge = g;
  edge["plane"]["normal"] = {1.0, 0.0, 0.0};
  CHECK_THROWS_WITH_AS(stages::near_lights_from("0 0 3\n", "pos.txt", edge),
                       doctest::Contains("edge-on"), UserError);
}
