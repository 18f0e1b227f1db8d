// math/ray_box.h against closed form: entry distances of axis rays and oblique rays, rays that
// graze an edge or a face (the box is closed), rays parallel to a pair of faces inside and
// outside their slab (no 0 * inf), an origin inside, misses, and a box behind the ray.
#include "math/ray_box.h"

#include <doctest/doctest.h>

#include <cmath>
#include <optional>

using namespace relight::math;

namespace {
const Box kBox{{-1.0, -2.0, 0.0}, {1.0, 2.0, 0.5}};
}  // namespace

TEST_CASE("ray_box: straight down onto the top face, from the camera's side (+z)") {
  // From (0.3, -1.2, 3) along -z: the top face z = 0.5 at t = 2.5.
  auto t = ray_box_entry({0.3, -1.2, 3.0}, {0, 0, -1}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(2.5));
  // A non-unit direction: t in its units (half as far).
  t = ray_box_entry({0.3, -1.2, 3.0}, {0, 0, -2}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(1.25));
}

TEST_CASE("ray_box: oblique rays enter through the face the closed form says") {
  // From (-3, 0, 0.25) toward (1, 0, 0): the face x = -1 at t = 2.
  auto t = ray_box_entry({-3.0, 0.0, 0.25}, {1, 0, 0}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(2.0));
  // From (-2, 0, 2.5) along (1, 0, -1)/sqrt2: reaches z = 0.5 at x = 0 (t = 2 sqrt2), inside
  // the face's x range; it reaches x = -1 earlier (t = sqrt2) but at z = 1.5, above the box.
  const double r2 = std::sqrt(2.0);
  t = ray_box_entry({-2.0, 0.0, 2.5}, {1 / r2, 0, -1 / r2}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(2.0 * r2));
  // The same ray from 1.25 lower enters through the side x = -1 (at z = 0.25, t = sqrt2).
  t = ray_box_entry({-2.0, 0.0, 1.25}, {1 / r2, 0, -1 / r2}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(r2));
}

TEST_CASE("ray_box: the box is closed, rays along its edges and faces hit") {
  // Straight down exactly on the edge x = 1 of the top face, and on the corner (1, 2).
  auto t = ray_box_entry({1.0, 0.0, 3.0}, {0, 0, -1}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(2.5));
  t = ray_box_entry({1.0, 2.0, 3.0}, {0, 0, -1}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(2.5));
  t = ray_box_entry({-1.0, -2.0, 3.0}, {0, 0, -1}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(2.5));
  // A diagonal ray that touches only the corner (1, 2, 0.5): it grazes, and that is a hit.
  t = ray_box_entry({2.0, 3.0, 1.5}, {-1, -1, -1}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(1.0));
  // Just outside the edge: a miss.
  CHECK_FALSE(ray_box_entry({1.0 + 1e-9, 0.0, 3.0}, {0, 0, -1}, kBox));
}

TEST_CASE("ray_box: rays parallel to a pair of faces (a direction component of 0)") {
  // Along +x at y = 0, z = 0.25 (parallel to the y and z faces, inside both slabs): hit.
  auto t = ray_box_entry({-5.0, 0.0, 0.25}, {1, 0, 0}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(4.0));
  // Parallel, in the plane of the top face z = 0.5: it runs along the face, a hit.
  t = ray_box_entry({-5.0, 0.0, 0.5}, {1, 0, 0}, kBox);
  REQUIRE(t);
  CHECK(*t == doctest::Approx(4.0));
  // Parallel, just above the top face: a miss, never NaN.
  CHECK_FALSE(ray_box_entry({-5.0, 0.0, 0.5 + 1e-12}, {1, 0, 0}, kBox));
  // Straight down beside the box (x outside the slab): a miss.
  CHECK_FALSE(ray_box_entry({1.5, 0.0, 3.0}, {0, 0, -1}, kBox));
}

TEST_CASE("ray_box: origin inside gives 0, a box behind the ray or off to the side is a miss") {
  auto t = ray_box_entry({0.0, 0.0, 0.25}, {0, 0, -1}, kBox);
  REQUIRE(t);
  CHECK(*t == 0.0);
  t = ray_box_entry({0.0, 0.0, 0.25}, {0, 0, 0}, kBox);  // no direction, from inside
  REQUIRE(t);
  CHECK(*t == 0.0);
  CHECK_FALSE(ray_box_entry({0.0, 0.0, 3.0}, {0, 0, 0}, kBox));
  CHECK_FALSE(ray_box_entry({0.0, 0.0, 3.0}, {0, 0, 1}, kBox));      // pointing away
  CHECK_FALSE(ray_box_entry({-3.0, 0.0, 3.0}, {1, 0, -0.1}, kBox));  // passes over it
}
