#include <doctest/doctest.h>

#include <cmath>

#include "base/error.h"
#include "ls_helpers.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stages/background.h"
#include "stages/evaluate.h"
#include "stages/frames.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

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

TEST_CASE("frames: the contact sheet tiles frames on a square grid with gutters") {
  std::vector<Image> frames;
  for (int k = 0; k < 5; ++k) frames.emplace_back(8, 4, 3, static_cast<float>(k + 1));
  Image s = contact_sheet(frames, 4);  // tiles shrink by 2 to 4 x 2
  CHECK(s.width == 3 * 4 + 4 * 2);
  CHECK(s.height == 2 * 2 + 3 * 2);
  CHECK(s.at(2, 2, 0) == 1.0f);          // first tile
  CHECK(s.at(2 + 4 + 2, 2, 0) == 2.0f);  // second tile
  CHECK(s.at(2, 2 + 2 + 2, 0) == 4.0f);  // fourth tile, second row
  CHECK(s.at(0, 0, 0) == 0.0f);          // gutter
  CHECK(frame_file_name(7, ".exr") == "0007.exr");
}

TEST_CASE("evaluate: relative RMSE and PSNR by their definitions") {
  Image ref(2, 1, 1), img(2, 1, 1);
  ref.data = {1.0f, 0.5f};
  img.data = {1.0f, 0.25f};
  ImageError e = compare_images(img, ref, nullptr);
  CHECK(e.relative_rmse == doctest::Approx(std::sqrt(0.0625 / 1.25)));
  CHECK(e.psnr_db == doctest::Approx(10 * std::log10(1.0 / (0.0625 / 2))));
  CHECK(compare_images(ref, ref, nullptr).psnr_db == 200.0);
  Image mask(2, 1, 1, 0.0f);
  mask.data[0] = 1.0f;
  CHECK(compare_images(img, ref, &mask).relative_rmse == 0.0);
}

TEST_CASE("evaluate: leave-one-light-out predicts a Lambertian image from its neighbours") {
  auto surfels = ls_test::random_surfels(30, 5);
  std::vector<std::array<double, 3>> inten;
  for (int i = 0; i < 200; ++i) inten.push_back({1.0 + 0.01 * (i % 7), 1.0, 0.9});
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(200), inten);
  Stack stack = ls_test::lambert_stack(surfels, lights);
  double nearest = 0, gaussian = 0;
  int counted = 0;
  for (int k = 0; k < 200; k += 9) {
    if (lights.directions[k].z < 0.5) continue;  // lights that light most surfels
    Image truth = stack_image(stack.view(), k);
    nearest +=
        compare_images(predict_left_out(stack.view(), lights, k, LooInterpolation::nearest, 0.1),
                       truth, nullptr)
            .relative_rmse;
    gaussian +=
        compare_images(predict_left_out(stack.view(), lights, k, LooInterpolation::gaussian, 0.15),
                       truth, nullptr)
            .relative_rmse;
    ++counted;
  }
  REQUIRE(counted > 3);
  // Both are rough (one light is missing), but a smooth blend of the neighbours beats
  // copying the nearest one for a smooth (Lambertian) reflectance.
  CHECK(nearest / counted < 0.5);
  CHECK(gaussian < nearest);
}
