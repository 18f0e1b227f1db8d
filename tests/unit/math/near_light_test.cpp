// Near lights (math/near_light.h): the pixel -> object-space mapping on the geometry plane,
// per-pixel directions and inverse-square gains, and the extremes (a light very close to the
// surface, a light in the plane, a pixel exactly at the light, one light, a light at the
// reference point): never a division by zero or a NaN.
#include <doctest/doctest.h>

#include <cmath>

#include "math/near_light.h"

using namespace relight::math;

namespace {
bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

TEST_CASE("near_light: pixels on the plane, y up, camera at +z") {
  NearGeometry g;
  g.view_width = 2.0;
  // 4 x 2 image: s = 0.5; pixel (0, 0) centre at x = -0.75, y = +0.25 (top row is up).
  Vec3 p = surface_point(g, 4, 2, 0, 0);
  CHECK(p.x == doctest::Approx(-0.75));
  CHECK(p.y == doctest::Approx(0.25));
  CHECK(p.z == doctest::Approx(0.0));
  // A tilted plane z = 0.5 x through (0, 0, 1): normal (-0.5, 0, 1).
  g.point = {0, 0, 1};
  g.normal = normalize({-0.5, 0, 1});
  p = surface_point(g, 4, 2, 3, 1);  // x = 0.75, y = -0.25
  CHECK(p.z == doctest::Approx(1.0 + 0.5 * 0.75));
  const Vec3 r = reference_point(g);
  CHECK(r.x == 0.0);
  CHECK(r.z == doctest::Approx(1.0));
  CHECK(near_geometry_problem(g).empty());
  NearGeometry edge = g;
  edge.normal = {1, 0, 0};
  CHECK(near_geometry_problem(edge).find("edge-on") != std::string::npos);
  NearGeometry zero = g;
  zero.view_width = 0;
  CHECK(!near_geometry_problem(zero).empty());
}

TEST_CASE("near_light: direction and inverse-square gain against hand values") {
  const Vec3 light{0, 0, 4};
  // From the reference point: the reference itself.
  NearSample s = near_sample(light, 4.0, {0, 0, 1}, {0, 0, 0});
  CHECK(s.gain == doctest::Approx(1.0));
  CHECK(s.direction.z == doctest::Approx(1.0));
  // From (3, 0, 0): distance 5, direction (-3, 0, 4) / 5, gain (4/5)^2.
  s = near_sample(light, 4.0, {0, 0, 1}, {3, 0, 0});
  CHECK(s.gain == doctest::Approx(16.0 / 25.0));
  CHECK(s.direction.x == doctest::Approx(-0.6));
  CHECK(s.direction.z == doctest::Approx(0.8));
}

TEST_CASE("near_light: extremes give finite values") {
  const Vec3 fallback{0, 0, 1};
  SUBCASE("a light very close to the surface") {
    const NearSample s = near_sample({0.1, 0.1, 1e-4}, 3.0, fallback, {0.1, 0.1, 0});
    CHECK(std::isfinite(s.gain));
    CHECK(s.gain == doctest::Approx((3.0 / 1e-4) * (3.0 / 1e-4)));
    CHECK(s.direction.z == doctest::Approx(1.0));
  }
  SUBCASE("a light exactly in the plane: a tangent direction") {
    const NearSample s = near_sample({2, 0, 0}, 2.0, fallback, {0.5, 0, 0});
    CHECK(s.direction.z == 0.0);
    CHECK(s.direction.x == doctest::Approx(1.0));
    CHECK(s.gain == doctest::Approx((2.0 / 1.5) * (2.0 / 1.5)));
  }
  SUBCASE("a pixel exactly at the light: the fallback direction, the clamped gain") {
    const NearSample s = near_sample({0.5, 0.5, 0}, 2.0, fallback, {0.5, 0.5, 0});
    CHECK(finite(s.direction));
    CHECK(s.direction.z == 1.0);
    CHECK(std::isfinite(s.gain));
    CHECK(s.gain == doctest::Approx(1.0 / (kMinDistanceFraction * kMinDistanceFraction)));
  }
}

TEST_CASE("near_light: reference directions, one light, a light at the reference point") {
  NearLights one;
  one.geometry.view_width = 1.0;
  one.positions = {{0, 3, 4}};
  REQUIRE(near_reference(one).empty());
  REQUIRE(one.reference_distances.size() == 1);
  CHECK(one.reference_distances[0] == doctest::Approx(5.0));
  CHECK(one.reference_directions[0].y == doctest::Approx(0.6));
  std::vector<Vec3> dirs;
  std::vector<double> gains;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      near_samples_at_pixel(one, 3, 3, i, j, dirs, gains);
      REQUIRE(dirs.size() == 1);
      CHECK(finite(dirs[0]));
      CHECK(std::abs(length(dirs[0]) - 1.0) < 1e-12);
      CHECK(std::isfinite(gains[0]));
    }
  // The centre pixel of an odd image is the reference point: gain 1.
  near_samples_at_pixel(one, 3, 3, 1, 1, dirs, gains);
  CHECK(gains[0] == doctest::Approx(1.0));
  NearLights bad = one;
  bad.positions = {{0, 3, 4}, {0, 0, 0}};
  const std::string why = near_reference(bad);
  CHECK(why.find("light 1 is at the reference point") != std::string::npos);
}

TEST_CASE("near_light: a bounding box: the top face where the ray hits, else the centre plane") {
  NearGeometry g;
  g.view_width = 4.0;  // 8 x 8 image: s = 0.5, pixel centres at +-0.25, +-0.75, ..., +-1.75
  g.box = Box{{-1.0, -0.5, -0.2}, {1.0, 0.75, 0.3}};
  CHECK(near_geometry_problem(g).empty());
  // Pixel (4, 4): x = 0.25, y = -0.25: on the box, its top face z = 0.3.
  Vec3 p = surface_point(g, 8, 8, 4, 4);
  CHECK(p.x == doctest::Approx(0.25));
  CHECK(p.y == doctest::Approx(-0.25));
  CHECK(p.z == doctest::Approx(0.3));
  // Pixel (0, 0): x = -1.75, y = 1.75: misses, the plane through the centre z = 0.05.
  p = surface_point(g, 8, 8, 0, 0);
  CHECK(p.x == doctest::Approx(-1.75));
  CHECK(p.z == doctest::Approx(0.05));
  // On the box's edge x = 1 exactly (object_point at world x, y): the box is closed, a hit.
  CHECK(object_point(g, 1.0, 0.0).z == doctest::Approx(0.3));
  CHECK(object_point(g, 1.0 + 1e-9, 0.0).z == doctest::Approx(0.05));
  CHECK(object_point(g, -1.0, -0.5).z == doctest::Approx(0.3));  // a corner
  // The reference point: the image centre, on the top face.
  CHECK(reference_point(g).z == doctest::Approx(0.3));
  // A far box (z around 100): still the top face, the ray starts above it.
  NearGeometry far = g;
  far.box = Box{{-1, -1, 99.0}, {1, 1, 101.0}};
  CHECK(object_point(far, 0.0, 0.0).z == doctest::Approx(101.0));
  NearGeometry below = g;
  below.box = Box{{-1, -1, -101.0}, {1, 1, -99.0}};
  CHECK(object_point(below, 0.0, 0.0).z == doctest::Approx(-99.0));
  // A box whose min is not below its max on every axis, and a non-finite corner.
  NearGeometry flat = g;
  flat.box = Box{{-1, -1, 0.3}, {1, 1, 0.3}};
  CHECK(near_geometry_problem(flat).find("box.min must be below box.max") != std::string::npos);
  NearGeometry inf = g;
  inf.box = Box{{-1, -1, 0}, {1, 1, INFINITY}};
  CHECK(near_geometry_problem(inf) == "every value must be finite");
  // The box replaces the plane: an edge-on normal does not matter then.
  g.normal = {1, 0, 0};
  CHECK(near_geometry_problem(g).empty());
}
