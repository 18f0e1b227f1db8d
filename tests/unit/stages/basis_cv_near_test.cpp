// The `auto` cross-validation (stages/basis_cv.h) on near lights: a synthetic plane under point
// lights at 1.5x its width, each pixel's light directions and inverse-square gains written
// here in closed form (not from math/near_light). Scored with the pixels' own directions and
// gains, a reflectance the model holds exactly is predicted exactly; the same samples scored
// as distant lights are measurably off. And the near score is the fit stages' own
// leave-one-light-out: fit_linear_basis / fit_lambertian_basis run here on the stack without
// each light in turn, evaluated at that light's direction at every pixel, give the same
// mean relative RMSE.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "math/lambertian.h"
#include "math/light_basis.h"
#include "math/near_light.h"
#include "math/rbf.h"
#include "stages/basis_cv.h"
#include "stages/basis_fit.h"

using namespace relight;
using math::Vec3;

namespace {

constexpr int kSize = 12;           // image kSize x kSize
constexpr double kViewWidth = 2.0;  // world units across the image
constexpr int kLights = 30;

/// The test's own pixel position (plane z = 0, y up, top row first).
Vec3 pixel_position(int i, int j) {
  const double s = kViewWidth / kSize;
  return {(i + 0.5 - kSize / 2.0) * s, (kSize / 2.0 - j - 0.5) * s, 0.0};
}

/// Point lights in front of the plane (z > 0.35 of their distance 3 from the origin), on a
/// spiral.
std::vector<Vec3> light_positions() {
  std::vector<Vec3> out;
  for (int k = 0; k < kLights; ++k) {
    const double z = 0.35 + 0.6 * (k + 0.5) / kLights;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = 2.399963229728653 * k;
    out.push_back({3.0 * r * std::sin(phi), 3.0 * r * std::cos(phi), 3.0 * z});
  }
  return out;
}

/// A reflectance: pixel (i, j), channel c, unit direction l toward the light.
using Reflectance = std::function<double(int, int, int, const Vec3&)>;

struct Capture {
  artifacts::LightSet lights;  ///< near: reference directions + positions
  stages::PixelLights pixels;  ///< every pixel's directions and gains (closed form)
  std::vector<float> samples;  ///< pixels x N x 3, intensities divided out
};

Capture make_capture(const Reflectance& f) {
  Capture cap;
  math::NearLights nl;
  nl.positions = light_positions();
  nl.geometry.view_width = kViewWidth;
  REQUIRE(math::near_reference(nl).empty());
  cap.lights.directions = nl.reference_directions;
  for (int k = 0; k < kLights; ++k)
    cap.lights.intensities.push_back({0.8 + 0.01 * k, 1.0, 1.2 - 0.01 * k});
  cap.lights.near = nl;
  for (int j = 0; j < kSize; ++j)
    for (int i = 0; i < kSize; ++i) {
      const Vec3 x = pixel_position(i, j);
      for (const Vec3& L : nl.positions) {
        const Vec3 d{L.x - x.x, L.y - x.y, L.z - x.z};
        const double r = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        const double r_ref = std::sqrt(L.x * L.x + L.y * L.y + L.z * L.z);
        const Vec3 l{d.x / r, d.y / r, d.z / r};
        const double gain = (r_ref / r) * (r_ref / r);
        cap.pixels.directions.push_back(l);
        cap.pixels.gains.push_back(gain);
        for (int c = 0; c < 3; ++c) cap.samples.push_back(static_cast<float>(gain * f(i, j, c, l)));
      }
    }
  return cap;
}

double ptm_reflectance(int i, int j, int c, const Vec3& l) {
  const double a = 0.3 + 0.02 * i + 0.05 * c, b = 0.1 + 0.01 * j;
  return a + b * l.x - 0.08 * l.y + 0.1 * l.x * l.x + 0.05 * l.y * l.y + 0.07 * l.x * l.y;
}

double lambert_reflectance(int i, int j, int c, const Vec3& l) {
  // Normals tilted across the image, albedo per channel: max(0, a . l) + ambient.
  const Vec3 n = math::normalize({0.2 * (i - 6) / 6.0, 0.15 * (j - 6) / 6.0, 1.0});
  const double albedo = 0.4 + 0.1 * c + 0.01 * i;
  return albedo * std::max(0.0, math::dot(n, l)) + 0.02;
}

stages::Candidate candidate(const std::string& name) {
  for (const auto& c : stages::all_candidates())
    if (c.name == name) return c;
  FAIL("no candidate " << name);
  return {};
}

double score(const Capture& cap, const std::string& name, bool near) {
  artifacts::LightSet lights = cap.lights;
  if (!near) lights.near.reset();
  const stages::CvScore s = stages::cross_validate(candidate(name), lights, cap.samples, {},
                                                   near ? &cap.pixels : nullptr);
  REQUIRE_MESSAGE(s.ok, name << ": " << s.skipped);
  return s.error;
}

/// The fit stages' leave-one-light-out by hand: for each light t, the near fit of the stack
/// without t, evaluated at t's direction at every pixel and multiplied by t's intensity and
/// gain there, against the image; the mean over t of the relative RMSE.
double fit_stage_lolo(const Capture& cap, const math::LightBasis& basis) {
  const std::size_t p = static_cast<std::size_t>(kSize) * kSize;
  const bool lambertian = basis.model == math::BasisModel::lambertian;
  double sum = 0;
  for (int t = 0; t < kLights; ++t) {
    artifacts::LightSet train;
    math::NearLights nl;
    nl.geometry = cap.lights.near->geometry;
    for (int i = 0; i < kLights; ++i)
      if (i != t) {
        nl.positions.push_back(cap.lights.near->positions[static_cast<std::size_t>(i)]);
        train.intensities.push_back(cap.lights.intensities[static_cast<std::size_t>(i)]);
      }
    REQUIRE(math::near_reference(nl).empty());
    train.directions = nl.reference_directions;
    train.near = nl;
    artifacts::Stack stack = artifacts::Stack::in_memory(kLights - 1, kSize, kSize, io::DType::f32);
    std::vector<float> planar(3 * p);
    for (int i = 0, row = 0; i < kLights; ++i) {
      if (i == t) continue;
      for (std::size_t q = 0; q < p; ++q)
        for (int c = 0; c < 3; ++c)
          planar[c * p + q] = static_cast<float>(cap.samples[(q * kLights + i) * 3 + c] *
                                                 cap.lights.intensities[i][c]);
      stack.set_planar(row++, planar.data());
    }
    math::LightBasis b = basis;
    // rbf as the cross-validation builds it: centred on the training lights, with the width
    // of the whole light set.
    if (b.model == math::BasisModel::rbf) {
      b.centres = train.directions;
      b.sigma = math::rbf_default_sigma(cap.lights.directions);
    }
    const artifacts::Stack coeffs =
        lambertian ? stages::fit_lambertian_basis(stack.view(), train, {})
                   : stages::fit_linear_basis(stack.view(), train, b, 1e-3, "test");
    const artifacts::StackView cv = coeffs.view();
    const int terms = lambertian ? math::kLambertianTerms : b.terms();
    std::vector<double> e(static_cast<std::size_t>(terms)), k(static_cast<std::size_t>(terms) * 3);
    double se = 0, ref = 0;
    for (std::size_t q = 0; q < p; ++q) {
      const Vec3 l = cap.pixels.directions[q * kLights + t];
      const double gain = cap.pixels.gains[q * kLights + t];
      for (int m = 0; m < terms; ++m)
        for (int c = 0; c < 3; ++c)
          k[m * 3 + c] = cv.f32[(static_cast<std::size_t>(m) * 3 + c) * p + q];
      if (!lambertian) b.eval(l, e.data());
      for (int c = 0; c < 3; ++c) {
        double pred = 0;
        if (lambertian) {
          pred = math::lambertian_value(k.data(), c, l);
        } else {
          for (int m = 0; m < terms; ++m) pred += e[m] * k[m * 3 + c];
        }
        const double in = cap.lights.intensities[t][c];
        pred = std::max(0.0, pred) * in * gain;
        const double truth = cap.samples[(q * kLights + t) * 3 + c] * in;
        se += (pred - truth) * (pred - truth);
        ref += truth * truth;
      }
    }
    sum += std::sqrt(se / ref);
  }
  return sum / kLights;
}

}  // namespace

TEST_CASE(
    "basis cv, near lights: a model the pixels hold exactly scores ~0, as distant it does not") {
  const Capture flat = make_capture([](int i, int j, int c, const Vec3&) {
    return 0.2 + 0.01 * i + 0.02 * j + 0.1 * c;  // constant in direction: what voronoi holds
  });
  const double v_near = score(flat, "voronoi", true), v_far = score(flat, "voronoi", false);
  MESSAGE("voronoi on a constant reflectance: near " << v_near << ", as distant " << v_far);
  CHECK(v_near < 1e-6);
  CHECK(v_far > 0.05);

  const Capture ptm = make_capture(ptm_reflectance);
  const double p_near = score(ptm, "ptm", true), p_far = score(ptm, "ptm", false);
  MESSAGE("ptm on a biquadratic reflectance: near " << p_near << ", as distant " << p_far);
  CHECK(p_near < 2e-3);
  CHECK(p_far > 0.03);
  CHECK(p_far > 20 * p_near);

  const Capture lam = make_capture(lambert_reflectance);
  const double l_near = score(lam, "lambertian", true), l_far = score(lam, "lambertian", false);
  MESSAGE("lambertian on a Lambertian reflectance: near " << l_near << ", as distant " << l_far);
  CHECK(l_near < 0.02);  // its ridge on the ambient term b biases it (math/lambertian.h)
  CHECK(l_far > 0.03);
  CHECK(l_far > 8 * l_near);
}

TEST_CASE("basis cv, near lights: the score is the fit stages' own leave-one-light-out") {
  // A reflectance none of the models holds exactly, so every error is well above rounding.
  const Capture cap = make_capture([](int i, int j, int c, const Vec3& l) {
    return lambert_reflectance(i, j, c, l) + 0.3 * std::pow(std::max(0.0, l.x), 6.0);
  });
  for (const char* name : {"ptm", "hsh2", "lambertian", "rbf"}) {
    const stages::Candidate c = candidate(name);
    const double cv = score(cap, name, true);
    const double by_hand = fit_stage_lolo(cap, c.basis);
    MESSAGE(std::string(name) << ": cross-validation " << cv << ", fit stages by hand " << by_hand
                              << ", as distant " << score(cap, name, false));
    CHECK(cv > 1e-3);
    CHECK(std::abs(cv - by_hand) < 1e-4 * by_hand);
  }
}
