// Light directions of office-room conditions (thesis 5.5): manual, importance sampling +
// k-means, energy median and energy centroid.
#include "stages/find_lights.h"

#include <doctest/doctest.h>

#include <cmath>

#include "base/error.h"
#include "math/latlong.h"
#include "math/sphere.h"

using namespace relight;
using namespace relight::stages;
using math::Vec3;

namespace {

Image spot_map(int w, int h, std::initializer_list<std::array<int, 2>> spots, float value,
               float background = 0.0f) {
  Image m(w, h, 3, background);
  for (const auto& s : spots)
    for (int c = 0; c < 3; ++c) m.at(s[0], s[1], c) = value;
  return m;
}

}  // namespace

TEST_CASE("manual points and rectangles give the directions through their centres") {
  std::vector<ManualLight> lights(3);
  lights[0].kind = ManualLight::Kind::pixel;
  lights[0].x = 5;
  lights[0].y = 3;
  lights[1].kind = ManualLight::Kind::rect;
  lights[1].x = 2;
  lights[1].y = 2;
  lights[1].w = 4;
  lights[1].h = 2;
  lights[2].theta = math::kPi / 2;  // +x
  lights[2].phi = math::kPi / 2;
  const auto d = manual_light_directions(lights, 16, 8);
  REQUIRE(d.size() == 3);
  const Vec3 p = math::latlong_pixel_direction(5, 3, 16, 8);
  CHECK(math::dot(d[0], p) == doctest::Approx(1.0));
  // The rectangle's centre is the corner between pixels (3, 2) and (4, 3): (u, v) = (4, 3).
  const Vec3 r = math::direction_from_latlong_coord({4.0, 3.0}, 16, 8);
  CHECK(math::dot(d[1], r) == doctest::Approx(1.0));
  CHECK(d[2].x == doctest::Approx(1.0));
  lights[1].w = 20;
  CHECK_THROWS_WITH_AS(manual_light_directions(lights, 16, 8),
                       doctest::Contains("light 1 is rectangle"), UserError);
}

TEST_CASE("energy centroid: one pixel gives its direction, pixels across the seam give -z") {
  const Image one = spot_map(32, 16, {{{20, 5}}}, 1e6f, 0.0f);  // a one-pixel sun
  const auto c1 = energy_centroid_direction(one);
  REQUIRE(c1);
  CHECK(math::dot(*c1, math::latlong_pixel_direction(20, 5, 32, 16)) == doctest::Approx(1.0));
  // Columns 0 and 31 of the equator rows are both next to -z: the centroid is -z, while an
  // average of pixel coordinates would give the map's centre, +z.
  const Image seam = spot_map(32, 16, {{{0, 7}}, {{31, 7}}, {{0, 8}}, {{31, 8}}}, 5.0f);
  const auto c2 = energy_centroid_direction(seam);
  REQUIRE(c2);
  CHECK(c2->z == doctest::Approx(-1.0).epsilon(1e-9));
  CHECK_FALSE(energy_centroid_direction(Image(8, 4, 3, 0.0f)));  // all-black map
}

TEST_CASE("energy median (5.5.3) is the pixel where the running energy reaches one half") {
  // A sun of 1e6 on a dim sky holds almost all the energy: the median is the sun.
  const Image sun = spot_map(32, 16, {{{9, 12}}}, 1e6f, 1e-3f);
  const auto m = energy_median_direction(sun);
  REQUIRE(m);
  CHECK(math::dot(*m, math::latlong_pixel_direction(9, 12, 32, 16)) == doctest::Approx(1.0));
  // Two equal spots in row order: the running sum reaches 0.5 exactly at the first.
  const Image two = spot_map(32, 16, {{{3, 4}}, {{3, 11}}}, 1.0f);
  // Rows 4 and 11 have equal solid angle (symmetric about the equator).
  CHECK(math::dot(*energy_median_direction(two), math::latlong_pixel_direction(3, 4, 32, 16)) ==
        doctest::Approx(1.0));
  CHECK_FALSE(energy_median_direction(Image(8, 4, 3, 0.0f)));
}

TEST_CASE("importance sampling + k-means finds two lights and their energy shares") {
  Image map = spot_map(64, 32, {{{10, 10}}, {{11, 10}}}, 3.0f);
  for (int c = 0; c < 3; ++c) map.at(45, 20, c) = 3.0f;  // half the energy of the pair
  const SampledLights s = importance_lights(map, 3000, 2, 17);
  REQUIRE(s.directions.size() == 2);
  const Vec3 a = math::direction_from_latlong_coord({11.0, 10.5}, 64, 32);
  const Vec3 b = math::latlong_pixel_direction(45, 20, 64, 32);
  const int ia = math::dot(s.directions[0], a) > math::dot(s.directions[1], a) ? 0 : 1;
  CHECK(math::angle_between(s.directions[static_cast<std::size_t>(ia)], a) < 0.05);
  CHECK(math::angle_between(s.directions[static_cast<std::size_t>(1 - ia)], b) < 0.05);
  // Shares follow energy (solid angle of rows 10 and 20 differs a little).
  const double ea = 2 * math::latlong_pixel_solid_angle(10, 64, 32);
  const double eb = math::latlong_pixel_solid_angle(20, 64, 32);
  CHECK(s.energy_share[static_cast<std::size_t>(ia)] ==
        doctest::Approx(ea / (ea + eb)).epsilon(0.05));
  CHECK(importance_lights(Image(8, 4, 3, 0.0f), 100, 2, 1).directions.empty());
}
