#include <doctest/doctest.h>

#include <cmath>

#include "base/error.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "synth/envmaps.h"
#include "synth/raster.h"
#include "synth/scene.h"
#include "synth/shading.h"
#include "synth/truth.h"

using namespace relight;
using namespace relight::synth;

namespace {

// A unit sphere filling a square view, constant albedo, given specular.
Scene sphere_scene(int size, Rgb albedo, Rgb specular, double roughness) {
  Scene s;
  s.name = "sphere";
  s.width = s.height = size;
  s.camera.width = 2.2;
  SceneObject o;
  o.id = "ball";
  o.shape = Shape::sphere;
  o.radii = {1, 1, 1};
  o.albedo.pattern = Pattern::constant;
  o.albedo.colour_a = albedo;
  o.specular.colour = specular;
  o.specular.roughness = roughness;
  s.objects.push_back(o);
  check_scene(s, "test");
  return s;
}

Image constant_env(int width, float value) { return Image(width, width / 2, 3, value); }

}  // namespace

TEST_CASE("a white Lambertian sphere in a uniform env of radiance L has radiance L") {
  const Scene s = sphere_scene(24, {1, 1, 1}, {0, 0, 0}, 0.5);
  const SurfaceBuffer b = cast_scene(s);
  const EnvLighting env(constant_env(64, 0.7f), 0.0, "uniform");
  for (EnvMethod m : {EnvMethod::exact, EnvMethod::grid}) {
    EnvShadeOptions o;
    o.method = m;
    o.grid_size = 32;
    const Image img = shade_env(b, env, o);
    int n = 0;
    for (std::size_t p = 0; p < b.pixel_count(); ++p) {
      if (!b.hit(p)) continue;
      ++n;
      for (int c = 0; c < 3; ++c)
        REQUIRE(img.data[3 * p + c] == doctest::Approx(0.7).epsilon(0.01));
    }
    CHECK(n > 300);
  }
}

TEST_CASE("a directional light of irradiance E gives albedo max(0, n.l) E / pi") {
  const Rgb albedo{0.8, 0.5, 0.2};
  Scene s = sphere_scene(32, albedo, {0, 0, 0}, 0.5);
  const SurfaceBuffer b = cast_scene(s);
  const math::Vec3 l = math::normalize(math::Vec3{0.6, 0.3, 0.5});
  const Rgb e{2.0, 3.0, 4.0};
  const Image img = shade_directional(b, l, e, {0, 0, 0});
  int lit = 0, dark = 0;
  for (int j = 0; j < 32; ++j) {
    for (int i = 0; i < 32; ++i) {
      double x = 0, y = 0;
      pixel_world_xy(s, i, j, x, y);
      if (x * x + y * y > 1.0) continue;
      // The normal of a unit sphere at (x, y) seen along -z, computed independently here.
      const math::Vec3 n{x, y, std::sqrt(1.0 - x * x - y * y)};
      const double cosine = std::max(0.0, math::dot(n, l));
      (cosine > 0 ? lit : dark) += 1;
      const double want[3] = {albedo.x * cosine * e.x / math::kPi,
                              albedo.y * cosine * e.y / math::kPi,
                              albedo.z * cosine * e.z / math::kPi};
      for (int c = 0; c < 3; ++c) {
        REQUIRE(img.at(i, j, c) == doctest::Approx(want[c]).epsilon(1e-4).scale(1e-6));
      }
    }
  }
  CHECK(lit > 100);
  CHECK(dark > 10);
}

TEST_CASE("the specular lobe integrates to its stated albedo (directional sum over the sphere)") {
  // Sum the directional response over a dense Fibonacci set of light directions: for radiance
  // 1 from every direction this is the directional albedo, which must equal ks where the lobe
  // is above the horizon.
  for (double roughness : {0.2, 0.35, 0.6}) {
    Scene s = sphere_scene(9, {0, 0, 0}, {0.5, 0.3, 0.1}, roughness);
    const SurfaceBuffer b = cast_scene(s);
    const std::size_t centre = 4 * 9 + 4;  // normal = +z: the lobe is centred on the normal
    REQUIRE(b.hit(centre));
    const int n = 20000;
    double sum[3] = {0, 0, 0};
    for (int k = 0; k < n; ++k) {
      const double y = 1.0 - (k + 0.5) * 2.0 / n;
      const double r = std::sqrt(1.0 - y * y);
      const double phi = 2.399963229728653 * k;
      const math::Vec3 l{r * std::sin(phi), y, r * std::cos(phi)};
      const Image img = shade_directional(b, l, {1, 1, 1}, {0, 0, 0});
      for (int c = 0; c < 3; ++c) sum[c] += img.data[3 * centre + c] * (4.0 * math::kPi / n);
    }
    CHECK(sum[0] == doctest::Approx(0.5).epsilon(0.02));
    CHECK(sum[1] == doctest::Approx(0.3).epsilon(0.02));
    CHECK(sum[2] == doctest::Approx(0.1).epsilon(0.02));
  }
}

TEST_CASE("the specular lobe integrates to ks in a uniform env where it clears the horizon") {
  const Scene s = sphere_scene(32, {0, 0, 0}, {0.6, 0.6, 0.6}, 0.2);
  const SurfaceBuffer b = cast_scene(s);
  const EnvLighting env(constant_env(128, 1.0f), 0.0, "uniform");
  for (EnvMethod m : {EnvMethod::exact, EnvMethod::grid}) {
    EnvShadeOptions o;
    o.method = m;
    const Image img = shade_env(b, env, o);
    int checked = 0;
    double worst_grazing = 1.0;
    for (std::size_t p = 0; p < b.pixel_count(); ++p) {
      if (!b.hit(p)) continue;
      const double nz = b.normal[3 * p + 2];
      if (nz > std::cos(30.0 * math::kPi / 180.0)) {
        REQUIRE(img.data[3 * p] == doctest::Approx(0.6).epsilon(0.02));
        ++checked;
      }
      worst_grazing = std::min(worst_grazing, static_cast<double>(img.data[3 * p]));
      // Never more than ks: the horizon only removes energy.
      REQUIRE(img.data[3 * p] <= 0.6 * 1.02);
    }
    CHECK(checked > 50);
    CHECK(worst_grazing < 0.5);  // near the rim the horizon cuts the lobe
  }
}

TEST_CASE("the normal-grid path agrees with per-pixel integration") {
  Scene s = default_scene();
  s.width = s.height = 32;
  const SurfaceBuffer b = cast_scene(s);
  for (EnvKind kind : {EnvKind::studio, EnvKind::sky}) {
    const EnvLighting env(make_envmap(kind, 96), 0.0, "env");
    EnvShadeOptions exact;
    exact.method = EnvMethod::exact;
    EnvShadeOptions grid;
    grid.grid_size = 128;
    const Image a = shade_env(b, env, exact);
    const Image g = shade_env(b, env, grid);
    double peak = 0, err = 0;
    for (std::size_t q = 0; q < a.data.size(); ++q) {
      peak = std::max(peak, static_cast<double>(a.data[q]));
      err = std::max(err, std::abs(static_cast<double>(a.data[q]) - g.data[q]));
    }
    CHECK(peak > 0.01);
    CHECK(err / peak < 0.02);
  }
}

TEST_CASE("rotating the truth equals rendering the rotated map") {
  Scene s = default_scene();
  s.width = s.height = 32;
  const Image map = make_envmap(EnvKind::sky, 128);
  TruthOptions o;
  o.method = EnvMethod::exact;
  const double angle = math::kPi / 2;  // a whole number of pixels: the rotated map is exact
  const Image a = truth_image(s, map, angle, o);
  const Image b = truth_image(s, math::rotate_latlong_y(map, angle), 0.0, o);
  double peak = 0, err = 0;
  for (std::size_t q = 0; q < a.data.size(); ++q) {
    peak = std::max(peak, static_cast<double>(a.data[q]));
    err = std::max(err, std::abs(static_cast<double>(a.data[q]) - b.data[q]));
  }
  CHECK(peak > 0.05);
  CHECK(err / peak < 1e-3);
  // And rotation matters: the sun moves from the right to the back.
  const Image c = truth_image(s, map, 0.0, o);
  double diff = 0;
  for (std::size_t q = 0; q < a.data.size(); ++q)
    diff = std::max(diff, std::abs(a.data[q] - c.data[q]) / peak);
  CHECK(diff > 0.1);
}

TEST_CASE("truth images are 0 outside the object and refuse bad env maps") {
  Scene s = default_scene();
  s.width = s.height = 16;
  Image map = make_envmap(EnvKind::uniform, 16);
  const TruthRenderer r(s);
  const Image img = r.render(map, 0.0);
  const Image mask = r.mask();
  for (std::size_t p = 0; p < mask.data.size(); ++p) {
    if (mask.data[p] == 0.0f) REQUIRE(img.data[3 * p] == 0.0f);
    if (mask.data[p] == 1.0f) REQUIRE(img.data[3 * p] > 0.0f);
  }
  map.at(3, 2, 1) = -1.0f;
  CHECK_THROWS_WITH_AS(r.render(map, 0.0, "e.exr"),
                       "e.exr: expected finite non-negative radiance, found -1 at pixel (3, 2) "
                       "channel G",
                       relight::UserError);
  Image grey(16, 8, 1, 1.0f);
  CHECK_THROWS_AS(r.render(grey, 0.0, "g.exr"), relight::UserError);
}
