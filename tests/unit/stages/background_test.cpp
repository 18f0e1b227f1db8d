#include "stages/background.h"

#include <doctest/doctest.h>

#include <cmath>

#include "base/error.h"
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
