#include "stages/frames.h"

#include <doctest/doctest.h>

#include <cmath>

#include "artifacts/frames.h"
#include "base/error.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stage_test_helpers.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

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
