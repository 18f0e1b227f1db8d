// Tests of lat-long importance sampling, spherical k-means and camera responses.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "math/kmeans_sphere.h"
#include "math/latlong.h"
#include "math/response.h"
#include "math/response_solve.h"
#include "math/sampling.h"
#include "math/sphere.h"

using namespace relight;
using namespace relight::math;

TEST_CASE("pixel probabilities are intensity times solid angle, normalised") {
  Image map(8, 4, 3, 0.0f);
  map.at(1, 0, 0) = 3.0f;  // intensity 1 in a polar row
  map.at(5, 1, 1) = 3.0f;  // intensity 1 in an equatorial row
  const LatLongDistribution d(map);
  const double s0 = latlong_pixel_solid_angle(0, 8, 4), s1 = latlong_pixel_solid_angle(1, 8, 4);
  CHECK(d.pixel_probability(1, 0) == doctest::Approx(s0 / (s0 + s1)));
  CHECK(d.pixel_probability(5, 1) == doctest::Approx(s1 / (s0 + s1)));
  CHECK(d.pixel_probability(0, 0) == 0.0);
}

TEST_CASE("sample and invert are inverse maps") {
  Image map(16, 8, 1, 0.0f);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  for (float& v : map.data) v = static_cast<float>(ud(rng) < 0.3 ? 0.0 : ud(rng));
  const LatLongDistribution d(map);
  REQUIRE_FALSE(d.empty());
  for (int s = 0; s < 200; ++s) {
    const double u1 = ud(rng), u2 = ud(rng);
    const LatLongCoord c = d.sample(u1, u2);
    const int i = static_cast<int>(c.u), j = static_cast<int>(c.v);
    CHECK(d.pixel_probability(i, j) > 0.0);  // never lands on an empty pixel
    const auto back = d.invert(c);
    CHECK(back[0] == doctest::Approx(u1).epsilon(1e-9));
    CHECK(back[1] == doctest::Approx(u2).epsilon(1e-9));
  }
}

TEST_CASE("importance samples follow the energy and are reproducible") {
  Image map(32, 16, 3, 0.0f);
  for (int c = 0; c < 3; ++c) {
    map.at(3, 8, c) = 1.0f;   // energy 1 x solid angle
    map.at(20, 8, c) = 3.0f;  // three times as much, same row
  }
  const auto a = importance_sample_directions(map, 4000, 42);
  const auto b = importance_sample_directions(map, 4000, 42);
  REQUIRE(a.size() == 4000);
  int heavy = 0;
  for (std::size_t s = 0; s < a.size(); ++s) {
    CHECK(a[s].x == b[s].x);
    if (latlong_pixel_from_direction(a[s], 32, 16).i == 20) ++heavy;
  }
  CHECK(heavy / 4000.0 == doctest::Approx(0.75).epsilon(0.04));
  CHECK(importance_sample_directions(Image(8, 4, 3, 0.0f), 10, 1).empty());  // all-black map
}

TEST_CASE("spherical k-means finds two clusters, one straddling the -z seam") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd(0.0, 0.05);
  const Vec3 seam = direction_from_angles(kPi / 2, kPi);  // -z: phi = +-pi
  const Vec3 up = direction_from_angles(0.3, 0.5);
  std::vector<Vec3> pts;
  for (int s = 0; s < 200; ++s) {
    const Vec3 base = s % 2 ? seam : up;
    pts.push_back(normalize(base + Vec3{nd(rng), nd(rng), nd(rng)}));
  }
  const SphereClusters cl = kmeans_sphere(pts, {}, 2, 9);
  REQUIRE(cl.centres.size() == 2);
  const double best_seam = std::max(dot(cl.centres[0], seam), dot(cl.centres[1], seam));
  const double best_up = std::max(dot(cl.centres[0], up), dot(cl.centres[1], up));
  CHECK(best_seam > std::cos(0.05));
  CHECK(best_up > std::cos(0.05));
  CHECK(cl.weights[0] + cl.weights[1] == doctest::Approx(200.0));
  // More clusters than distinct points: no duplicates are invented.
  const std::vector<Vec3> two = {seam, up};
  CHECK(kmeans_sphere(two, {}, 5, 1).centres.size() == 2);
}

TEST_CASE("analytic responses invert known encodings") {
  CameraResponse srgb;
  CHECK(srgb.linear(0.5, 0) == doctest::Approx(0.214041).epsilon(1e-5));  // IEC 61966-2-1
  CHECK(srgb.linear(0.0, 0) == 0.0);
  CHECK(srgb.linear(1.0, 0) == doctest::Approx(1.0));
  CameraResponse g{ResponseCurve::gamma, 2.2, {}};
  CHECK(g.linear(0.5, 1) == doctest::Approx(std::pow(0.5, 2.2)));
  CHECK(hat_weight(0.5, 0.0, 1.0) == 1.0);
  CHECK(hat_weight(0.0, 0.0, 1.0) == 0.0);
  CHECK(hat_weight(1.0, 0.0, 1.0) == 0.0);
  CHECK(hat_weight(0.25, 0.0, 1.0) == doctest::Approx(0.5));
}

TEST_CASE("Debevec-Malik recovers a gamma response from synthetic brackets") {
  // Scene radiances spread over 4 decades, 6 exposures one stop apart, camera z = X^(1/2.2).
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> ud(-4.0, 0.0);
  const int pixels = 120;
  std::vector<double> log_t;
  for (int k = 0; k < 6; ++k) log_t.push_back(std::log(std::pow(2.0, k - 3)));
  std::vector<std::uint8_t> codes;
  for (int i = 0; i < pixels; ++i) {
    const double e = std::pow(10.0, ud(rng));
    for (double lt : log_t) {
      const double x = std::min(1.0, e * std::exp(lt) * 4.0);
      codes.push_back(static_cast<std::uint8_t>(std::lround(255.0 * std::pow(x, 1 / 2.2))));
    }
  }
  const auto g = solve_debevec_malik(codes, pixels, log_t, 10.0);
  // g is ln X up to a constant: compare differences over the well-exposed codes.
  const double offset = g[128] - 2.2 * std::log(128.0 / 255.0);
  for (int z = 30; z <= 240; z += 15) {
    const double truth = 2.2 * std::log(z / 255.0);
    CHECK(g[z] - offset == doctest::Approx(truth).epsilon(0.03));
  }
  for (int z = 1; z < 256; ++z) CHECK(g[z] >= g[z - 1]);
}
