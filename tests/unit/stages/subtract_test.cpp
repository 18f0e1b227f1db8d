// Subtraction (5.4.3, 5.4.4).
#include "stages/subtract.h"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "base/error.h"

using namespace relight;
using namespace relight::stages;

TEST_CASE("subtraction removes overlaps and indirect light, keeps and reports negatives") {
  Image full(2, 1, 3, 0.0f), half(2, 1, 3, 0.0f), dark(2, 1, 3, 0.1f);
  for (int c = 0; c < 3; ++c) {
    full.at(0, 0, c) = 1.0f;
    half.at(0, 0, c) = 0.4f;
    full.at(1, 0, c) = 0.2f;
    half.at(1, 0, c) = 0.3f;  // noise: the half window looks brighter here
  }
  const Image* subs[] = {&half};
  // Signed by default (issue 14): a clamp here would bias every condition's noise upward.
  const SubtractResult r = subtract_images(full, subs);
  CHECK(r.difference.at(0, 0, 1) == doctest::Approx(0.6f));
  CHECK(r.difference.at(1, 0, 1) == doctest::Approx(-0.1f));
  CHECK(r.clamped_values == 3);
  CHECK(r.clamped_fraction() == doctest::Approx(0.3 / (0.3 + 1.8)));
  const SubtractResult clamped = subtract_images(full, subs, true);
  CHECK(clamped.difference.at(1, 0, 1) == 0.0f);
  CHECK(clamped.clamped_fraction() == doctest::Approx(r.clamped_fraction()));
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
