// Mirror-ball detection on the repo's real balls: the UW photometric-stereo chrome sphere
// (12 pictures, one light each, ../shared/data) against the circle of its own hand-made mask
// (centroid and area of chrome.mask.tga: a truth made by other people, by other means), and
// the sample capture's tiny probes against the circles captures/sample/capture.yaml declares.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "io/image_io.h"
#include "math/ball_detect.h"

using namespace relight;

// This ball is a hard case: a dark room, the ball reflecting almost nothing but the one light
// (its rim shows only as a faint arc), plus a lens-flare ring around the highlight. Measured:
// 8 of 12 pictures within 3.1 px and 1.9 % of the mask circle (r 119.5; 6 of them within 1.2 px
// and 1.2 %), three take the flare ring (confidence 0.31-0.33), one is rejected (0.16).
TEST_CASE("ball_detect data: UW chrome sphere agrees with its mask in 8 of 12 pictures") {
  const std::filesystem::path dir = std::filesystem::path(RELIGHT_SHARED_DATA) / "reflectance/uw_psm/psmImages/chrome";
  if (!std::filesystem::is_directory(dir)) {
    MESSAGE("skipped: no shared data at " << dir.string());
    return;
  }
  const Image mask = io::read_image(dir / "chrome.mask.tga");
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask.at(x, y, 0) > 0.5f) sx += x + 0.5, sy += y + 0.5, n += 1;
  REQUIRE(n > 1000);
  const double cx = sx / n, cy = sy / n, r = std::sqrt(n / M_PI);
  int agree = 0;
  double worst_pos = 0, worst_r = 0;
  for (int i = 0; i < 12; ++i) {
    const Image img = io::read_image(dir / ("chrome." + std::to_string(i) + ".tga"));
    const math::BallSearch found = math::find_mirror_ball(img);
    if (found.candidates.empty() || found.candidates.front().confidence < math::kConvincingBall) continue;
    const math::BallCircle& b = found.candidates.front();
    const double pos = std::hypot(b.cx - cx, b.cy - cy), rad = 100 * std::abs(b.r - r) / r;
    MESSAGE("chrome." << i << ": " << pos << " px, " << rad << " %, confidence " << b.confidence);
    if (pos > 3.5 || rad > 2.5) continue;
    ++agree;
    worst_pos = std::max(worst_pos, pos), worst_r = std::max(worst_r, rad);
  }
  MESSAGE("UW chrome vs mask circle (" << cx << ", " << cy << ") r " << r << ": " << agree
                                      << " of 12 agree, worst " << worst_pos << " px, " << worst_r << " %");
  CHECK(agree >= 8);
}

// The sample's 8x8 probes are disks of pixels 1..6 (centre (4, 4), r 3 in our convention); the
// manifest declares [3.5, 3.5, 3], pixel centres at integer coordinates (the half-pixel slack
// circle_inside_image allows): agreement within 0.75 px.
TEST_CASE("ball_detect data: the sample capture's 8x8 probes (declared circle [3.5, 3.5, 3])") {
  const std::filesystem::path dir =
      std::filesystem::path(RELIGHT_TEST_DATA).parent_path().parent_path() / "captures/sample/images";
  for (const char* name : {"window_full_ball.png", "window_half_ball.png", "lamp_ball.png"}) {
    const math::BallSearch found = math::find_mirror_ball(io::read_image(dir / name));
    INFO(name);
    REQUIRE(!found.candidates.empty());
    const math::BallCircle& b = found.candidates.front();
    MESSAGE(name << ": (" << b.cx << ", " << b.cy << ") r " << b.r << " confidence " << b.confidence);
    CHECK(std::hypot(b.cx - 3.5, b.cy - 3.5) <= 0.75);
    CHECK(std::abs(b.r - 3) <= 0.5);
  }
}
