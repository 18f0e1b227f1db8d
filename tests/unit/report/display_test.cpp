// The report's display images and colours: box down-scaling, the viridis colour map.
#include "report/display.h"

#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <string>

using namespace relight;

TEST_CASE("report: down-scaling keeps the box mean and the aspect") {
  report::Rgb8 im;
  im.width = 4;
  im.height = 2;
  im.rgb = {0, 0, 0, 100, 100, 100, 10, 20, 30, 10, 20, 30,
            0, 0, 0, 100, 100, 100, 10, 20, 30, 10, 20, 30};
  const report::Rgb8 s = report::downscale(im, 2, 2);
  REQUIRE(s.width == 2);
  REQUIRE(s.height == 1);
  CHECK(s.px(0, 0)[0] == 50);
  CHECK(s.px(1, 0)[2] == 30);
}

TEST_CASE("report: viridis runs from dark purple to yellow, brighter at each stop") {
  CHECK(report::viridis(0.0) == std::array<std::uint8_t, 3>{68, 1, 84});
  CHECK(report::viridis(1.0) == std::array<std::uint8_t, 3>{253, 231, 37});
  CHECK(report::viridis(-5.0) == report::viridis(0.0));
  auto luma = [](std::array<std::uint8_t, 3> c) {
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  };
  for (int i = 1; i <= 16; ++i)
    CHECK(luma(report::viridis(i / 16.0)) > luma(report::viridis((i - 1) / 16.0)));
  CHECK(report::viridis_css_gradient().find("rgb(253,231,37))") != std::string::npos);
}
