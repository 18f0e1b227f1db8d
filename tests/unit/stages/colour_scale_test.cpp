// Colour scaling (5.4.2).
#include "stages/colour_scale.h"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "base/error.h"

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
