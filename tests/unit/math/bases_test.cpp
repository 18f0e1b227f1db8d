// Tests of the fitted lighting bases: each basis recovers known coefficients from its own
// samples, the hemispherical harmonics are orthonormal on the hemisphere (integrated
// numerically, independent of the fit), the robust Lambertian fit ignores shadowed samples,
// rank-deficient light sets give a clear reason (never NaN), and the env-map projection
// integrates a uniform sky to its analytic values.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "math/basis_projection.h"
#include "math/hsh.h"
#include "math/lambertian.h"
#include "math/light_basis.h"
#include "math/ridge.h"
#include "math/sphere.h"

using namespace relight::math;

namespace {

std::vector<Vec3> hemisphere_lights(int n, unsigned seed, double min_z = 0.1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> out;
  while (static_cast<int>(out.size()) < n) {
    Vec3 d{u(rng), u(rng), u(rng)};
    const double l = length(d);
    if (l < 0.1 || l > 1.0) continue;
    d = (1.0 / l) * d;
    if (d.z >= min_z) out.push_back(d);
  }
  return out;
}

// Fits `basis` to samples of known coefficients through the ridge pseudo-inverse.
double recovery_error(const LightBasis& basis, const std::vector<Vec3>& lights) {
  const int n = static_cast<int>(lights.size());
  const int j = basis.terms();
  std::vector<double> a(static_cast<std::size_t>(n) * j);
  for (int i = 0; i < n; ++i) basis.eval(lights[i], &a[static_cast<std::size_t>(i) * j]);
  std::vector<double> truth(static_cast<std::size_t>(j));
  for (int t = 0; t < j; ++t) truth[t] = std::sin(1.0 + 0.7 * t);
  std::vector<double> y(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < j; ++t) y[i] += a[static_cast<std::size_t>(i) * j + t] * truth[t];
  const std::vector<double> p = ridge_pseudo_inverse(a, n, j, 0.0);
  REQUIRE(p.size() == static_cast<std::size_t>(j) * n);
  double worst = 0;
  for (int t = 0; t < j; ++t) {
    double c = 0;
    for (int i = 0; i < n; ++i) c += p[static_cast<std::size_t>(t) * n + i] * y[i];
    worst = std::max(worst, std::abs(c - truth[t]));
  }
  return worst;
}

}  // namespace

TEST_CASE("ptm, hsh 1-3 and rbf recover known coefficients from 40 lights") {
  const auto lights = hemisphere_lights(40, 7);
  LightBasis ptm;
  ptm.model = BasisModel::ptm;
  CHECK(recovery_error(ptm, lights) < 1e-8);
  for (int order = 1; order <= 3; ++order) {
    LightBasis h;
    h.model = BasisModel::hsh;
    h.order = order;
    CHECK(h.terms() == (order + 1) * (order + 1));
    CHECK(recovery_error(h, lights) < 1e-7);
  }
  LightBasis rbf;
  rbf.model = BasisModel::rbf;
  rbf.centres = hemisphere_lights(12, 3);
  rbf.sigma = 0.6;
  CHECK(recovery_error(rbf, lights) < 1e-6);
}

TEST_CASE("hemispherical harmonics are orthonormal on the upper hemisphere") {
  const int order = 3, j = hsh_terms(order);
  std::vector<double> gram(static_cast<std::size_t>(j) * j, 0.0), v(static_cast<std::size_t>(j));
  // Midpoint rule in (cos theta, phi): dOmega = d(cos theta) d(phi).
  const int nu = 400, nphi = 400;
  for (int a = 0; a < nu; ++a)
    for (int b = 0; b < nphi; ++b) {
      const double z = (a + 0.5) / nu, phi = kTwoPi * (b + 0.5) / nphi;
      const double s = std::sqrt(1 - z * z);
      hsh_eval(order, {s * std::cos(phi), s * std::sin(phi), z}, v.data());
      const double w = (1.0 / nu) * (kTwoPi / nphi);
      for (int p = 0; p < j; ++p)
        for (int q = 0; q < j; ++q) gram[static_cast<std::size_t>(p) * j + q] += w * v[p] * v[q];
    }
  for (int p = 0; p < j; ++p)
    for (int q = 0; q < j; ++q)
      CHECK(gram[static_cast<std::size_t>(p) * j + q] ==
            doctest::Approx(p == q ? 1.0 : 0.0).epsilon(0).scale(1).epsilon(2e-3));
}

TEST_CASE("too few or degenerate lights: a clear reason, never NaN") {
  LightBasis ptm;
  ptm.model = BasisModel::ptm;
  const auto five = hemisphere_lights(5, 11);
  std::vector<double> a(5 * 6);
  for (int i = 0; i < 5; ++i) ptm.eval(five[i], &a[i * 6]);
  std::string why;
  CHECK(ridge_pseudo_inverse(a, 5, 6, 1e-3, &why).empty());
  CHECK(why.find("determine only 5 of the 6") != std::string::npos);
  // 20 lights in one plane (x = 0): u = 0 for all, so the u terms are undetermined.
  std::vector<Vec3> plane;
  for (int i = 0; i < 20; ++i) plane.push_back({0.0, std::sin(0.1 * i - 1), std::cos(0.1 * i - 1)});
  std::vector<double> b(20 * 6);
  for (int i = 0; i < 20; ++i) ptm.eval(plane[i], &b[i * 6]);
  CHECK(design_rank(b, 20, 6) == 3);
  CHECK(ridge_pseudo_inverse(b, 20, 6, 1e-3).empty());
  // One light: the Lambertian fit falls back to finite values.
  LambertianFitOptions o;
  std::vector<int> order;
  double c[12];
  const float y[3] = {0.5f, 0.25f, 0.0f};
  fit_lambertian_pixel({Vec3{0, 0, 1}}, y, o, c, order);
  for (double v : c) CHECK(std::isfinite(v));
  CHECK(lambertian_value(c, 0, {0, 0, 1}) == doctest::Approx(0.5).epsilon(0.05));
}

TEST_CASE("the Lambertian fit leaves the shadowed samples out and recovers a and b") {
  const Vec3 n = normalize(Vec3{0.5, 0.2, 0.8});
  const double rho = 0.7, amb = 0.05;
  std::vector<Vec3> lights = hemisphere_lights(30, 5, -0.3);
  std::vector<float> y;
  int shadowed = 0;
  for (const Vec3& l : lights) {
    const double v = rho * std::max(0.0, dot(n, l)) + amb;
    shadowed += dot(n, l) <= 0;
    for (int c = 0; c < 3; ++c) y.push_back(static_cast<float>(v * (1 + 0.5 * c)));
  }
  REQUIRE(shadowed > 0);
  REQUIRE(shadowed <= 30 * 0.4);
  LambertianFitOptions o;
  o.drop_dark = 0.4;
  o.drop_bright = 0.0;
  o.lambda = 0.0;
  o.ambient_ridge = 0.0;
  std::vector<int> order;
  double c[12];
  fit_lambertian_pixel(lights, y.data(), o, c, order);
  for (int ch = 0; ch < 3; ++ch) {
    const double k = 1 + 0.5 * ch;
    CHECK(c[0 * 3 + ch] == doctest::Approx(rho * n.x * k).epsilon(1e-4));
    CHECK(c[2 * 3 + ch] == doctest::Approx(rho * n.z * k).epsilon(1e-4));
    CHECK(c[3 * 3 + ch] == doctest::Approx(amb * k).epsilon(1e-3));
  }
  // Keeping the shadows (no samples dropped) biases the fit: the test can fail.
  o.drop_dark = 0.0;
  fit_lambertian_pixel(lights, y.data(), o, c, order);
  CHECK(std::abs(c[3 * 3] - amb) > 1e-3);
}

TEST_CASE("a uniform sky projects to its analytic integrals") {
  relight::Image sky(64, 32, 3, 1.0f);
  const std::vector<Vec3> lights = hemisphere_lights(20, 9);
  const std::vector<std::array<double, 3>> ones(lights.size(), {1.0, 1.0, 1.0});
  LightBasis ptm;
  ptm.model = BasisModel::ptm;
  // nearest: every direction counts, so the constant term integrates to 4 pi.
  const auto p = project_envmap(sky, {0.0, 1.0}, ptm, lights, ones, OutsideLight::nearest);
  REQUIRE(p.size() == 2);
  CHECK(p[0].weights[5 * 3] == doctest::Approx(kFourPi).epsilon(1e-9));
  CHECK(p[1].weights[5 * 3] == doctest::Approx(kFourPi).epsilon(1e-9));
  CHECK(p[0].alpha == doctest::Approx(kFourPi).epsilon(1e-9));
  // fade: less light, none of it negative.
  const auto f = project_envmap(sky, {0.0}, ptm, lights, ones, OutsideLight::fade);
  CHECK(f[0].weights[5 * 3] < kFourPi);
  CHECK(f[0].weights[5 * 3] > 0);
  // Lambertian, a sky of radiance 1 from everywhere (lights covering the sphere, so no
  // direction is outside): irradiance pi for every normal, relit = rho pi + b 4 pi.
  std::vector<Vec3> sphere;
  for (int s = 0; s < 200; ++s) {
    const double z = 1 - 2 * (s + 0.5) / 200, r = std::sqrt(1 - z * z), a = 2.39996 * s;
    sphere.push_back({r * std::cos(a), r * std::sin(a), z});
  }
  const std::vector<std::array<double, 3>> ones200(sphere.size(), {1.0, 1.0, 1.0});
  LightBasis lam;
  lam.model = BasisModel::lambertian;
  const auto q = project_envmap(sky, {0.0}, lam, sphere, ones200, OutsideLight::nearest);
  REQUIRE(q[0].weights.size() == static_cast<std::size_t>(kLambertianRelightTerms) * 3);
  double t[kLambertianRelightTerms];
  const Vec3 n = normalize(Vec3{0.3, -0.4, 0.7});
  lambertian_relight_terms(0.5 * n.x, 0.5 * n.y, 0.5 * n.z, 0.1, t);
  double relit = 0;
  for (int m = 0; m < kLambertianRelightTerms; ++m) relit += q[0].weights[m * 3] * t[m];
  CHECK(relit == doctest::Approx(0.5 * kPi + 0.1 * kFourPi).epsilon(0.01));
}
