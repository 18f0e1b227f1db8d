#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "synth/raster.h"
#include "synth/scene.h"

using namespace relight;
using namespace relight::synth;

namespace {

std::string message_of(const std::string& yaml) {
  try {
    parse_scene(yaml, "s.yaml");
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal = R"(scene: ball
image: {width: 16, height: 8}
objects:
  - id: ball
    shape: sphere
    centre: [0, 0, 0]
    radius: 0.5
    albedo: {pattern: constant, colours: [[0.5, 0.5, 0.5]]}
)";

}  // namespace

TEST_CASE("the built-in scene parses and matches captures/scenes/egg.yaml") {
  const Scene s = default_scene();
  CHECK(s.name == "egg");
  REQUIRE(s.objects.size() == 1);
  CHECK(s.objects[0].shape == Shape::ellipsoid);
  const std::filesystem::path file =
      std::filesystem::path(RELIGHT_SOURCE_DIR) / "captures" / "scenes" / "egg.yaml";
  CHECK(read_file_text(file) == std::string(default_scene_yaml()));
}

TEST_CASE("scene_to_yaml round-trips every field") {
  Scene a = default_scene();
  a.objects[0].albedo.pattern = Pattern::checker;
  a.objects[0].centre = {0.1, -0.2, 0.3};
  a.background = {0.01, 0.02, 0.03};
  const Scene b = parse_scene(scene_to_yaml(a), "round.yaml");
  CHECK(b.name == a.name);
  CHECK(b.seed == a.seed);
  CHECK(b.width == a.width);
  CHECK(b.camera.width == a.camera.width);
  CHECK(b.background.z == a.background.z);
  CHECK(b.objects[0].centre.y == a.objects[0].centre.y);
  CHECK(b.objects[0].radii.x == a.objects[0].radii.x);
  CHECK(b.objects[0].albedo.pattern == Pattern::checker);
  CHECK(b.objects[0].albedo.colour_b.x == a.objects[0].albedo.colour_b.x);
  CHECK(b.objects[0].specular.roughness == a.objects[0].specular.roughness);
}

TEST_CASE("scene errors name the file, line, field, what was expected and what was found") {
  CHECK(message_of(std::string(kMinimal) + "backgrund: [0, 0, 0]\n") ==
        "s.yaml:9:1: scene file: unknown key 'backgrund', did you mean 'background'?");
  std::string bad_radius = kMinimal;
  bad_radius.replace(bad_radius.find("radius: 0.5"), 11, "radius: -1");
  CHECK(message_of(bad_radius) ==
        "s.yaml:7:13: objects[0].radius: expected a number in [1e-06, 1000000], found -1");
  std::string bad_pattern = kMinimal;
  bad_pattern.replace(bad_pattern.find("constant"), 8, "chequer");
  CHECK(message_of(bad_pattern) ==
        "s.yaml:8:23: objects[0].albedo.pattern: expected one of constant, checker, stripes, "
        "noise, found 'chequer', did you mean 'checker'?");
  std::string energy = kMinimal;
  energy.replace(energy.find("[[0.5, 0.5, 0.5]]}"), 18,
                 "[[0.5, 0.9, 0.5]]}\n    specular: {colour: [0.2, 0.2, 0.2]}");
  CHECK(message_of(energy).find("expected albedo + specular colour <= 1 in every channel "
                                "(energy conservation), found 1.1 in channel g") !=
        std::string::npos);
  const std::string two = std::string(kMinimal) +
                          "  - {id: b2, shape: sphere, centre: [0.5, 0, 0], radius: 0.5, "
                          "albedo: {pattern: constant, colours: [[0.1, 0.1, 0.1]]}}\n";
  CHECK(message_of(two).find("bounding spheres are disjoint") != std::string::npos);
  CHECK(message_of("scene: [1\n").find("s.yaml:") == 0);
  CHECK(message_of("scene: x\n").find("missing required key 'image'") != std::string::npos);
}

TEST_CASE("ray casting: a unit sphere's normals and mask follow the orthographic camera") {
  Scene s = parse_scene(kMinimal, "s.yaml");
  s.width = 40;
  s.height = 40;
  s.camera.width = 2.0;
  s.objects[0].radii = {1, 1, 1};
  const SurfaceBuffer b = cast_scene(s);
  int hits = 0;
  for (int j = 0; j < 40; ++j) {
    for (int i = 0; i < 40; ++i) {
      double x = 0, y = 0;
      pixel_world_xy(s, i, j, x, y);
      const std::size_t p = static_cast<std::size_t>(j) * 40 + i;
      const bool inside = x * x + y * y <= 1.0;
      REQUIRE(b.hit(p) == inside);
      if (!inside) continue;
      ++hits;
      CHECK(b.normal[3 * p] == doctest::Approx(x).epsilon(1e-5));
      CHECK(b.normal[3 * p + 1] == doctest::Approx(y).epsilon(1e-5));
      CHECK(b.normal[3 * p + 2] >= 0.0f);
    }
  }
  // The disk covers pi/4 of the square view.
  CHECK(hits == doctest::Approx(1600 * 0.7853981).epsilon(0.03));
  // Top row is +y: pixel (20, 2) is near the top of the sphere.
  CHECK(b.normal[3 * (2 * 40 + 20) + 1] > 0.8f);
}

TEST_CASE("albedo textures are deterministic, bounded and vary") {
  Scene s = default_scene();
  const SceneObject& o = s.objects[0];
  double lo = 1, hi = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.0314;
    const math::Vec3 p{o.centre.x + o.radii.x * std::sin(t), o.centre.y + o.radii.y * std::cos(t),
                       o.centre.z};
    const Rgb a = albedo_at(o, s.seed, p);
    const Rgb b = albedo_at(o, s.seed, p);
    CHECK(a.x == b.x);
    CHECK(a.x >= 0.0);
    CHECK(a.x <= 1.0);
    lo = std::min(lo, a.x);
    hi = std::max(hi, a.x);
  }
  CHECK(hi - lo > 0.05);
}
