// Pins DESIGN.md "Conventions" for directions and spherical angles (thesis eq. 3.2, 4.2.1).
#include "math/sphere.h"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

using namespace relight::math;

namespace {
void check_vec(Vec3 a, Vec3 b, double tol = 1e-12) {
  CHECK(std::abs(a.x - b.x) <= tol);
  CHECK(std::abs(a.y - b.y) <= tol);
  CHECK(std::abs(a.z - b.z) <= tol);
}
}  // namespace

TEST_CASE("sphere: axes of d(theta, phi) follow eq. 3.2 (y up, phi = 0 toward +z)") {
  check_vec(direction_from_angles(0.0, 1.234), {0, 1, 0});
  check_vec(direction_from_angles(kPi, -0.3), {0, -1, 0});
  check_vec(direction_from_angles(kPi / 2, 0.0), {0, 0, 1});
  check_vec(direction_from_angles(kPi / 2, kPi / 2), {1, 0, 0});
  check_vec(direction_from_angles(kPi / 2, -kPi / 2), {-1, 0, 0});
  check_vec(direction_from_angles(kPi / 2, kPi), {0, 0, -1});
}

TEST_CASE("sphere: angles_from_direction inverts direction_from_angles (atan2, not atan)") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> t(1e-3, kPi - 1e-3), p(-kPi + 1e-9, kPi);
  for (int k = 0; k < 2000; ++k) {
    const double theta = t(rng), phi = p(rng);
    const Vec3 d = direction_from_angles(theta, phi);
    CHECK(std::abs(length(d) - 1.0) < 1e-14);
    const SphericalAngles a = angles_from_direction(3.5 * d);  // length does not matter
    CHECK(std::abs(a.theta - theta) < 1e-12);
    CHECK(std::abs(a.phi - phi) < 1e-12);
  }
  // Quadrants atan would confuse: z < 0.
  CHECK(std::abs(angles_from_direction({1, 0, -1}).phi - 3 * kPi / 4) < 1e-15);
  CHECK(std::abs(angles_from_direction({-1, 0, -1}).phi + 3 * kPi / 4) < 1e-15);
}

TEST_CASE("sphere: the seam phi = +-pi and the poles") {
  // -z is the seam; approached from +x phi -> +pi, from -x phi -> -pi.
  CHECK(angles_from_direction({0, 0, -1}).phi == doctest::Approx(kPi).epsilon(1e-15));
  CHECK(angles_from_direction({1e-9, 0, -1}).phi == doctest::Approx(kPi).epsilon(1e-8));
  CHECK(angles_from_direction({-1e-9, 0, -1}).phi == doctest::Approx(-kPi).epsilon(1e-8));
  // Poles: theta 0 / pi and phi pinned to 0 (atan2(0, -0) would be pi).
  const SphericalAngles up = angles_from_direction({0, 2, -0.0});
  CHECK(up.theta == 0.0);
  CHECK(up.phi == 0.0);
  const SphericalAngles down = angles_from_direction({0, -1, 0});
  CHECK(down.theta == doctest::Approx(kPi).epsilon(1e-15));
  CHECK(down.phi == 0.0);
  // Near the pole the atan2 form keeps precision acos would lose.
  CHECK(angles_from_direction({1e-10, 1, 0}).theta == doctest::Approx(1e-10).epsilon(1e-6));
  const SphericalAngles zero = angles_from_direction({0, 0, 0});
  CHECK(std::isfinite(zero.theta));
  CHECK(std::isfinite(zero.phi));
}

TEST_CASE("sphere: rotate_y adds the angle to phi and keeps theta") {
  check_vec(rotate_y({0, 0, 1}, kPi / 2), {1, 0, 0});
  check_vec(rotate_y({1, 0, 0}, kPi / 2), {0, 0, -1});
  const Vec3 d = direction_from_angles(0.7, -2.9);
  for (double a : {0.1, 1.0, -2.5, 7.0}) {
    const SphericalAngles r = angles_from_direction(rotate_y(d, a));
    CHECK(std::abs(r.theta - 0.7) < 1e-12);
    CHECK(std::abs(std::remainder(r.phi - (-2.9 + a), kTwoPi)) < 1e-12);
  }
}

TEST_CASE("sphere: angle_between") {
  CHECK(angle_between({1, 0, 0}, {0, 1, 0}) == doctest::Approx(kPi / 2));
  CHECK(angle_between({1, 0, 0}, {-1, 0, 0}) == doctest::Approx(kPi));
  CHECK(angle_between({1, 0, 0}, {1, 1e-9, 0}) == doctest::Approx(1e-9).epsilon(1e-6));
}
