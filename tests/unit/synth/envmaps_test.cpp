#include <doctest/doctest.h>

#include <cmath>

#include "base/error.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "synth/envmaps.h"

using namespace relight;
using namespace relight::synth;

namespace {

// Irradiance on a surface with normal n: sum of L max(0, n.d) dOmega.
double irradiance(const Image& map, const math::Vec3& n, int c) {
  double e = 0;
  for (int j = 0; j < map.height; ++j) {
    const double sa = math::latlong_pixel_solid_angle(j, map.width, map.height);
    for (int i = 0; i < map.width; ++i) {
      const math::Vec3 d = math::latlong_pixel_direction(i, j, map.width, map.height);
      e += map.at(i, j, c) * std::max(0.0, math::dot(n, d)) * sa;
    }
  }
  return e;
}

}  // namespace

TEST_CASE("procedural env maps have their stated energies") {
  const Image u = make_envmap(EnvKind::uniform, 64);
  CHECK(u.width == 64);
  CHECK(u.height == 32);
  CHECK(math::latlong_energy(u)[0] == doctest::Approx(4.0 * math::kPi).epsilon(1e-6));
  const Image sun = make_envmap(EnvKind::sun, 256);
  CHECK(irradiance(sun, sun_direction(), 1) == doctest::Approx(kSunIrradiance).epsilon(0.02));
  CHECK(irradiance(sun, -1.0 * sun_direction(), 1) == doctest::Approx(0.0));
  const Image px = make_envmap(EnvKind::single_pixel, 128);
  int nonzero = 0;
  math::Vec3 where;
  for (int j = 0; j < px.height; ++j) {
    for (int i = 0; i < px.width; ++i) {
      if (px.at(i, j) > 0) {
        ++nonzero;
        where = math::latlong_pixel_direction(i, j, px.width, px.height);
      }
    }
  }
  CHECK(nonzero == 1);
  CHECK(irradiance(px, where, 0) == doctest::Approx(1.0).epsilon(1e-5));
  const Image sky = make_envmap(EnvKind::sky, 64);
  CHECK(sky.at(32, 1, 2) > sky.at(32, 1, 0));    // blue zenith
  CHECK(sky.at(32, 30, 0) < sky.at(32, 15, 0));  // dark ground
  const Image studio = make_envmap(EnvKind::studio, 64);
  CHECK(math::latlong_energy(studio)[0] > 1.0);
}

TEST_CASE("env maps are deterministic and kinds are checked") {
  const Image a = make_envmap(EnvKind::studio, 32);
  const Image b = make_envmap(EnvKind::studio, 32);
  CHECK(a.data == b.data);
  CHECK_THROWS_WITH_AS(parse_env_kind("skye"),
                       "synth envmap --kind: expected one of uniform, sky, sun, studio, "
                       "single_pixel, found 'skye', did you mean 'sky'?",
                       UserError);
  CHECK_THROWS_AS(make_envmap(EnvKind::sky, 7), UserError);
}

TEST_CASE("area light coverage is fractional and sums to the light's solid angle") {
  AreaLight l;
  l.kind = AreaLight::Kind::disc;
  l.theta = 1.0;
  l.phi = 0.5;
  l.radius = 0.05;  // smaller than a pixel of a 64 x 32 map
  l.radiance = {1, 1, 1};
  Image map(64, 32, 3, 0.0f);
  add_area_light(map, l, 16);
  const double omega = 2 * math::kPi * (1 - std::cos(0.05));
  CHECK(math::latlong_energy(map)[0] == doctest::Approx(omega).epsilon(0.03));
  // A rectangle that wraps across the -z seam.
  AreaLight r;
  r.kind = AreaLight::Kind::rect;
  r.theta0 = 1.0;
  r.theta1 = 1.5;
  r.phi0 = 3.0;
  r.phi1 = 3.5;
  Image m2(128, 64, 3, 0.0f);
  add_area_light(m2, r, 8);
  const double want = (std::cos(1.0) - std::cos(1.5)) * 0.5;
  CHECK(math::latlong_energy(m2)[0] == doctest::Approx(want).epsilon(0.02));
}
