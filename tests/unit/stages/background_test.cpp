#include "stages/background.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stage_test_helpers.h"

using namespace relight;
using namespace relight::stages;

TEST_CASE("background: the pinhole looks along -z with the thesis's field of view") {
  // The centre of the image sees -z; the thesis's corner direction (-0.5, 0.5, -1) is the
  // top-left corner of a square image at the default field of view.
  math::Vec3 c = background_direction(49.5, 49.5, 100, 100, kThesisBackgroundFovDeg);
  CHECK(c.z == doctest::Approx(-1.0));
  math::Vec3 corner = background_direction(-0.5, -0.5, 100, 100, kThesisBackgroundFovDeg);
  math::Vec3 expected = math::normalize({-0.5, 0.5, -1.0});
  CHECK(corner.x == doctest::Approx(expected.x));
  CHECK(corner.y == doctest::Approx(expected.y));
  CHECK(corner.z == doctest::Approx(expected.z));
}

TEST_CASE("background: a rotated env map shows up behind the object as L(rotate_y(d, -a))") {
  // An env map that is bright only toward +x (phi = pi/2). Unrotated, the camera (looking at
  // -z) sees none of it; rotated by -90 degrees, +x content moves to phi = 0 (+z)... and by +90
  // degrees it moves to phi = pi, i.e. -z, right in front of the camera.
  Image env(64, 32, 3, 0.0f);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) {
      math::Vec3 d = math::latlong_pixel_direction(i, j, 64, 32);
      float v = d.x > 0.9 ? 1.0f : 0.0f;
      for (int c = 0; c < 3; ++c) env.at(i, j, c) = v;
    }
  Image bg0 = render_background(env, 0.0, 8, 8, 30.0);
  Image bg90 = render_background(env, 90.0, 8, 8, 30.0);
  CHECK(bg0.at(4, 4, 0) == doctest::Approx(0.0));
  CHECK(bg90.at(4, 4, 0) == doctest::Approx(1.0));
}

TEST_CASE("background: compositing keeps the object and shows the map elsewhere") {
  Image relit(2, 1, 3, 0.25f), bg(2, 1, 3, 4.0f), mask(2, 1, 1, 0.0f);
  mask.data[0] = 1.0f;
  Image out = composite_background(relit, bg, mask);
  CHECK(out.at(0, 0, 1) == 0.25f);
  CHECK(out.at(1, 0, 1) == 4.0f);
  Image wrong(3, 1, 1);
  CHECK_THROWS_WITH_AS(object_mask_from_image(wrong, 2, 1, "m.png"),
                       "m.png: the object mask is 3x1, but the light-stage images are 2x1",
                       UserError);
}

namespace {

/// A map with structure everywhere: smooth variation, a sharp band across the -z seam and
/// distinct top and bottom rows (the poles).
Image structured_env(int w, int h) {
  Image env(w, h, 3);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      for (int c = 0; c < 3; ++c) {
        double v = 1.0 + 0.5 * std::sin(0.7 * i + c) * std::cos(0.45 * j);
        if (i == 0 || i == w - 1) v += 3.0 + c;  // the seam's two columns differ sharply
        if (j == 0) v = 10.0 + c;                 // north pole row
        if (j == h - 1) v = 0.1 * (c + 1);        // south pole row
        env.at(i, j, c) = static_cast<float>(v);
      }
  return env;
}

}  // namespace

TEST_CASE("background: the table's one lookup per pixel equals the ray-traced background") {
  // Near the poles (a tall frame with a 170-degree field of view reaches 89 degrees of
  // elevation at its top and bottom rows) and across the seam (the camera looks at -z, the
  // map's left/right edge, at rotation 0), at rotations that wrap either way.
  const Image env = structured_env(32, 16);
  struct Camera {
    int w, h;
    double fov;
  };
  for (const Camera cam : {Camera{9, 64, 170.0}, Camera{24, 16, 53.13}, Camera{5, 3, 1.0}}) {
    CAPTURE(cam.w);
    const BackgroundTable t = background_table(cam.w, cam.h, cam.fov, env.width, env.height);
    for (double a : {0.0, 1e-7, 11.25, 90.0, 179.99, 180.0, -45.0, 359.999, 360.0, 725.5}) {
      CAPTURE(a);
      const Image want = render_background(env, a, cam.w, cam.h, cam.fov);
      std::vector<float> got(want.data.size(), -1.0f);
      background_at_rotation(t, env, a, 2.0f, nullptr, got.data());
      double worst = 0;
      for (std::size_t q = 0; q < got.size(); ++q)
        worst = std::max(worst, std::abs(got[q] - 2.0 * want.data[q]) / (2.0 * want.data[q]));
      CHECK(worst < 2e-4);
    }
  }
  // The rows do reach the poles' rows, and the seam's sharp columns show up.
  const BackgroundTable tall = background_table(9, 64, 170.0, env.width, env.height);
  CHECK(tall.xy[1] < 0.3f);                            // top-left pixel: within the first row
  CHECK(tall.xy[tall.xy.size() - 1] > env.height - 1.3f);  // bottom-right: the last row
}

TEST_CASE("background: the table skips object pixels and survives a write and read") {
  const Image env = structured_env(16, 8);
  const BackgroundTable t = background_table(4, 3, 60.0, 16, 8);
  std::vector<float> mask(12, 0.0f), out(36, -7.0f);
  mask[5] = 1.0f;
  background_at_rotation(t, env, 30.0, 1.0f, mask.data(), out.data());
  CHECK(out[15] == -7.0f);  // pixel 5 (object) untouched
  CHECK(out[0] != -7.0f);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "relight_background_test_table";
  std::filesystem::remove_all(dir);
  write_background_table(dir / "table", t);
  const BackgroundTable r = read_background_table(dir / "table");
  CHECK(r.width == 4);
  CHECK(r.height == 3);
  CHECK(r.env_width == 16);
  CHECK(r.env_height == 8);
  CHECK(r.xy == t.xy);
  // A table for another map size is refused by the frames stage; a damaged index here.
  write_file_atomic(dir / "table" / "table.json", "{\"env_width\": 16}");
  CHECK_THROWS_WITH_AS(read_background_table(dir / "table"), doctest::Contains("table.json"),
                       UserError);
  std::filesystem::remove_all(dir);
}
