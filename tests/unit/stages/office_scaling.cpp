// Colour scaling (5.4.2) and subtraction (5.4.3, 5.4.4).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "base/error.h"
#include "stages/colour_scale.h"
#include "stages/subtract.h"

using namespace relight;
using namespace relight::stages;

TEST_CASE("colour factors are the wall patch's reference / tinted ratio (eq. 5.1-5.3)") {
  // A wall lit orange: tinted = reference / alpha with the thesis's alphas.
  const std::array<double, 3> alpha = {0.58696, 0.6471, 0.780822};
  Image ref(6, 4, 3, 0.0f), tinted(6, 4, 3, 0.0f);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < 3; ++c) {
        ref.at(x, y, c) = 0.5f + 0.01f * x;
        tinted.at(x, y, c) = static_cast<float>(ref.at(x, y, c) / alpha[c]);
      }
  const PixelRect patch{1, 1, 3, 2};
  const auto a = colour_scale_factors(patch_mean(ref, patch), patch_mean(tinted, patch));
  for (int c = 0; c < 3; ++c) CHECK(a[c] == doctest::Approx(alpha[c]).epsilon(1e-5));
  scale_channels(tinted, a);
  CHECK(tinted.at(5, 3, 2) == doctest::Approx(ref.at(5, 3, 2)).epsilon(1e-5));
  CHECK_THROWS_WITH_AS(patch_mean(ref, {4, 0, 3, 1}), doctest::Contains("inside the 6x4 image"),
                       UserError);
  Image black(6, 4, 3, 0.0f);
  CHECK_THROWS_WITH_AS(colour_scale_factors(patch_mean(ref, patch), patch_mean(black, patch)),
                       doctest::Contains("red channel"), UserError);
}

TEST_CASE("subtraction removes overlaps and indirect light, clamps and reports negatives") {
  Image full(2, 1, 3, 0.0f), half(2, 1, 3, 0.0f), dark(2, 1, 3, 0.1f);
  for (int c = 0; c < 3; ++c) {
    full.at(0, 0, c) = 1.0f;
    half.at(0, 0, c) = 0.4f;
    full.at(1, 0, c) = 0.2f;
    half.at(1, 0, c) = 0.3f;  // noise: the half window looks brighter here
  }
  const Image* subs[] = {&half};
  const SubtractResult r = subtract_images(full, subs);
  CHECK(r.difference.at(0, 0, 1) == doctest::Approx(0.6f));
  CHECK(r.difference.at(1, 0, 1) == 0.0f);
  CHECK(r.clamped_values == 3);
  CHECK(r.clamped_fraction() == doctest::Approx(0.3 / (0.3 + 1.8)));
  const Image* both[] = {&half, &dark};
  CHECK(subtract_images(full, both).difference.at(0, 0, 0) == doctest::Approx(0.5f));
  Image wrong(3, 1, 3, 0.0f);
  const Image* bad[] = {&wrong};
  CHECK_THROWS_WITH_AS(subtract_images(full, bad), doctest::Contains("subtrahend 0 is 3x1"),
                       UserError);
  const Image* none[] = {&dark};
  const Image black(2, 1, 3, 0.0f);
  CHECK(subtract_images(black, none).clamped_fraction() == doctest::Approx(1.0));
}
