// The many-rotation truth (synth/truth_rotations.h) against the brute force it replaces:
// shade_env with EnvMethod::exact, a fresh point-sampled integration of the rotated map per
// rotation, on a scene with a sharp lobe (roughness 0.12, exponent 137) and a matte textured
// object, under a map with bright spots at the north pole, beside the south pole and on the
// phi seam (columns 0 and W-1), at rotations on the shift grid and between shifts; point-sampled
// (one sample per map pixel) and with the map's pixels as patches (against the brute force of
// the map upsampled by nearest neighbour, which is the same patches).
#include <doctest/doctest.h>

#include <cmath>

#include "math/latlong.h"
#include "math/sphere.h"
#include "stages/evaluate.h"
#include "synth/raster.h"
#include "synth/scene.h"
#include "synth/shading.h"
#include "synth/truth_rotations.h"

using namespace relight;
using namespace relight::synth;

namespace {

Scene two_objects(int size) {
  Scene s;
  s.name = "two";
  s.width = size;
  s.height = size * 3 / 4;
  s.camera.width = 5.2;
  SceneObject shiny;
  shiny.id = "shiny";
  shiny.centre = {-1.2, 0.0, 0.0};
  shiny.albedo.colour_a = {0.5, 0.4, 0.3};
  shiny.specular.colour = {0.3, 0.3, 0.3};
  shiny.specular.roughness = 0.12;
  SceneObject matte;
  matte.id = "matte";
  matte.shape = Shape::ellipsoid;
  matte.centre = {1.35, 0.0, 0.0};
  matte.radii = {0.9, 1.2, 0.8};
  matte.albedo.pattern = Pattern::checker;
  matte.albedo.colour_a = {0.8, 0.7, 0.6};
  matte.albedo.colour_b = {0.2, 0.3, 0.4};
  matte.specular.colour = {0.05, 0.08, 0.05};
  matte.specular.roughness = 0.5;
  s.objects = {shiny, matte};
  check_scene(s, "test");
  return s;
}

// A sky-ish gradient plus small bright spots at the pole, near the other pole and on the seam.
Image spotty_map(int w) {
  const int h = w / 2;
  Image m(w, h, 3, 0.0f);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      float* p = m.pixel(i, j);
      const float sky = j < h / 2 ? 0.3f + 0.2f * static_cast<float>(i) / w : 0.05f;
      p[0] = sky * 0.8f;
      p[1] = sky * 0.9f;
      p[2] = sky;
    }
  auto spot = [&](int i, int j, float r, float g, float b) {
    float* p = m.pixel((i + w) % w, j);
    p[0] = r;
    p[1] = g;
    p[2] = b;
  };
  for (int i = 0; i < w; i += 7) spot(i, 0, 20, 18, 15);  // the north pole row
  spot(0, h / 3, 200, 190, 150);                          // the seam
  spot(w - 1, h / 3 + 1, 150, 150, 200);
  spot(w / 3, h - 2, 80, 60, 40);  // beside the south pole
  spot(w / 2 + 3, h / 2 - 2, 300, 280, 250);
  return m;
}

double rel_rmse(const Image& a, const Image& b) {
  return stages::compare_images(a, b, nullptr).relative_rmse;
}

}  // namespace

// The map upsampled by nearest neighbour: the same constant-radiance patches, as f x g points.
Image upsampled(const Image& m, int f, int g) {
  Image out(m.width * f, m.height * g, 3);
  for (int j = 0; j < out.height; ++j)
    for (int i = 0; i < out.width; ++i)
      for (int c = 0; c < 3; ++c) out.pixel(i, j)[c] = m.pixel(i / f, j / g)[c];
  return out;
}

double worst_error(const SurfaceBuffer& surface, const Image& reference_map,
                   const std::vector<Image>& fast, const std::vector<double>& angles,
                   std::size_t first, std::size_t last) {
  EnvShadeOptions exact;
  exact.method = EnvMethod::exact;
  double worst = 0;
  for (std::size_t k = first; k < last; ++k)
    worst = std::max(worst, rel_rmse(fast[k], shade_env(surface, EnvLighting(reference_map,
                                                                            angles[k], "ref"),
                                                        exact)));
  return worst;
}

TEST_CASE("rotation truth: point-sampled, it is the brute-force integration at every shift") {
  const Scene scene = two_objects(40);
  const SurfaceBuffer surface = cast_scene(scene);
  const Image map = spotty_map(64);
  RotationTruthOptions o;
  o.min_shifts = 64;  // F = 1: one sample per map column, shifts of 5.625 deg
  o.min_rows = 1;     // G = 1: one per row
  const double step = 2.0 * math::kPi / 64;
  // Rotation 0, one shift, a half turn, the last shift before the seam, a negative angle.
  const std::vector<double> on = {0.0, step, math::kPi, 63 * step, -3 * step};
  const std::vector<Image> fast = render_rotations(surface, map, on, "spotty", o);
  REQUIRE(fast.size() == on.size());
  const double e = worst_error(surface, map, fast, on, 0, on.size());
  MESSAGE("point-sampled rotation truth vs brute force: " << e);
  CHECK(e < 2e-5);  // the same sum; float GEMMs in the brute force
  // A wrong rotation sense would fail: the image at +3 shifts is not the one at -3.
  EnvShadeOptions exact;
  exact.method = EnvMethod::exact;
  CHECK(rel_rmse(fast.back(), shade_env(surface, EnvLighting(map, 3 * step, "m"), exact)) > 0.05);
}

TEST_CASE("rotation truth: the map as patches, on and between shifts") {
  const Scene scene = two_objects(32);
  const SurfaceBuffer surface = cast_scene(scene);
  const Image map = spotty_map(32);  // 32 x 16: F = 720 / 32 -> 23, G = 360 / 16 -> 23
  RotationTruthOptions o;
  const int f = (o.min_shifts + 31) / 32, g = (o.min_rows + 15) / 16;
  const double step = 2.0 * math::kPi / (32 * f);
  const std::vector<double> angles = {0.0, 5 * step, math::kPi, -3 * step, 0.3 * step, 1.234};
  const std::vector<Image> fast = render_rotations(surface, map, angles, "spotty", o);
  // The patches are exactly the points of the map upsampled f x g by nearest neighbour.
  const Image fine = upsampled(map, f, g);
  const double on = worst_error(surface, fine, fast, angles, 0, 4);
  const double off = worst_error(surface, fine, fast, angles, 4, 6);
  MESSAGE("patch rotation truth vs brute force: on shifts " << on << ", between " << off);
  CHECK(on < 2e-5);
  CHECK(off < 0.01);  // linear interpolation over 0.49 deg
  // And it is not the point-sampled coarse map (which misses what lies between pixel centres).
  const double coarse = worst_error(surface, map, fast, angles, 0, 1);
  CHECK(coarse > 10 * on);
}

TEST_CASE("rotation truth: refuses a bad map and is 0 outside the objects") {
  const Scene scene = two_objects(24);
  const SurfaceBuffer surface = cast_scene(scene);
  Image bad = spotty_map(16);
  bad.pixel(3, 2)[1] = -1.0f;
  CHECK_THROWS(render_rotations(surface, bad, {0.0}, "bad"));
  const std::vector<Image> f = render_rotations(surface, spotty_map(16), {0.3}, "ok");
  REQUIRE(f.size() == 1);
  for (std::size_t p = 0; p < surface.pixel_count(); ++p)
    if (!surface.hit(p)) CHECK(f[0].data[3 * p] == 0.0f);
}
