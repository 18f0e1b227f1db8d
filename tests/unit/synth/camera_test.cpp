#include <doctest/doctest.h>

#include <cmath>

#include "manifest/capture.h"
#include "synth/camera.h"

using namespace relight;
using namespace relight::synth;

TEST_CASE("the shutter ladder is the camera's 1/3-stop scale, labels parse to their values") {
  const auto& ladder = shutter_ladder();
  REQUIRE(ladder.size() == 52);
  CHECK(ladder.front().label == "1/4000");
  CHECK(ladder.back().label == "30\"");
  for (std::size_t i = 1; i < ladder.size(); ++i) {
    const double stops = std::log2(ladder[i].seconds / ladder[i - 1].seconds);
    CHECK(stops == doctest::Approx(1.0 / 3.0).epsilon(0.35));  // nominal values round
    // The manifest decoder reads our labels back as the durations we exposed with.
    CHECK(manifest::parse_shutter(ladder[i].label) == doctest::Approx(ladder[i].seconds));
  }
  // Every 3 steps is one stop to within the camera's rounding (1/15 -> 1/8 -> 1/4).
  const int i15 = nearest_shutter_index(1.0 / 15);
  CHECK(ladder[static_cast<std::size_t>(i15)].label == "1/15");
  CHECK(ladder[static_cast<std::size_t>(i15 + 3)].label == "1/8");
  CHECK(ladder[static_cast<std::size_t>(i15 - 6)].label == "1/60");
  CHECK(nearest_shutter_index(1e-9) == 0);
  CHECK(nearest_shutter_index(1e9) == 51);
}

TEST_CASE("brackets reproduce the stated exposure ratios where not clipped") {
  // A ramp of radiances over four decades, exposed at -2/0/+2 stops around 1/60.
  Image radiance(200, 50, 3);
  for (int y = 0; y < 50; ++y)
    for (int x = 0; x < 200; ++x)
      for (int c = 0; c < 3; ++c)
        radiance.at(x, y, c) = static_cast<float>(std::pow(10.0, x / 50.0 - 1.0));
  const auto& ladder = shutter_ladder();
  const int mid = nearest_shutter_index(1.0 / 15);
  for (bool noise : {false, true}) {
    ExposureSettings s;
    s.noise = noise;
    double lin[3][200] = {};
    for (int b = 0; b < 3; ++b) {
      s.shutter = ladder[static_cast<std::size_t>(mid + 6 * (b - 1))].seconds;
      const Image ldr = expose_ldr(radiance, s, 5, static_cast<std::uint64_t>(b));
      for (int x = 0; x < 200; ++x) {
        double sum = 0;
        for (int y = 0; y < 50; ++y) sum += linear_from_code(ldr.at(x, y, 1), Encoding::srgb);
        lin[b][x] = sum / 50;
      }
    }
    int compared = 0;
    for (int b = 1; b < 3; ++b) {
      const double stated = ladder[static_cast<std::size_t>(mid + 6 * (b - 1))].seconds /
                            ladder[static_cast<std::size_t>(mid + 6 * (b - 2))].seconds;
      for (int x = 0; x < 200; ++x) {
        const double lo = lin[b - 1][x], hi = lin[b][x];
        if (lo < 0.02 || hi > 0.9) continue;  // too dark for 8 bits, or near clipping
        CHECK(hi / lo == doctest::Approx(stated).epsilon(0.03));
        ++compared;
      }
    }
    CHECK(compared > 40);
  }
}

TEST_CASE("LDR exposure clips, quantises to 8 bits and is deterministic") {
  Image r(8, 8, 3, 0.3f);
  r.at(1, 1, 1) = 100.0f;
  ExposureSettings s;
  s.shutter = 1.0;
  const Image a = expose_ldr(r, s, 1, 2);
  const Image b = expose_ldr(r, s, 1, 2);
  const Image c = expose_ldr(r, s, 1, 3);
  CHECK(a.data == b.data);
  CHECK(a.data != c.data);
  CHECK(a.at(1, 1, 1) == 1.0f);  // clipped
  for (float v : a.data) {
    CHECK(v * 255.0f == doctest::Approx(std::round(v * 255.0f)).epsilon(1e-6));
    CHECK(v >= 0.0f);
  }
  // Program mode: a brighter scene meters a shorter shutter.
  Image dim(4, 4, 3, 0.1f), bright(4, 4, 3, 10.0f);
  CHECK(program_shutter_index(bright, s) < program_shutter_index(dim, s));
  CHECK(program_shutter_index(bright, s) == nearest_shutter_index(0.18 / 10.0));
}
