// Mirror-ball detection on synthetic photographs: a chrome ball (a procedural environment
// reflected by probe.h's mirror mapping, 4x4 supersampled so the true circle is known to
// sub-pixel precision) pasted on a cluttered background, at several sizes and positions, with
// occluders, decoys (a matte ball, a ring) and noise. Truth is the circle the ball was drawn
// in; detection shares no code with the drawing.
#include "math/ball_detect.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "math/probe.h"

using namespace relight;
using namespace relight::math;

namespace {

// A lit room: warm floor, blue-grey walls with coloured panels by azimuth, a bright lamp
// (the ball reflects it brighter than the dimmer table and wall it stands against).
void environment(Vec3 d, float* rgb) {
  const double az = std::atan2(d.x, -d.z);
  double v = d.y < 0 ? 0.35 + 0.1 * std::sin(9 * az) : 0.6 + 0.35 * d.y;
  double r = v, g = v, b = v * 1.2;
  if (d.y > -0.1 && d.y < 0.5 && std::sin(4 * az) > 0.3) r *= 2.2, g *= 1.1, b *= 0.4;  // panels
  if (d.y > -0.2 && std::cos(7 * az) > 0.8) r *= 0.3, g *= 0.5, b *= 0.5;  // dark posts
  const Vec3 lamp = normalize(Vec3{0.4, 0.7, 0.5});
  if (dot(d, lamp) > 0.995) r = g = b = 8.0;
  rgb[0] = static_cast<float>(r), rgb[1] = static_cast<float>(g), rgb[2] = static_cast<float>(b);
}

struct Scene {
  int w = 320, h = 240;
  double cx = 160, cy = 120, r = 50;
  unsigned seed = 1;
  double noise = 0.0;      // Gaussian noise sigma, in linear units (background ~0.1 .. 0.6)
  int clutter = 25;        // random rectangles in the background
  bool occlude = false;    // a dark bar over a quarter of the ball's rim
  bool decoys = false;     // a matte grey ball and a bright ring elsewhere
  bool hdr = false;        // linear values up to 8 (else 8-bit-like codes 0 .. 255)
};

Image render(const Scene& s) {
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<double> U(0, 1);
  Image im(s.w, s.h, 3);
  for (int y = 0; y < s.h; ++y)
    for (int x = 0; x < s.w; ++x)
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = static_cast<float>(0.12 + 0.1 * x / s.w + 0.03 * c);
  for (int k = 0; k < s.clutter; ++k) {
    const int x0 = static_cast<int>(U(rng) * s.w), y0 = static_cast<int>(U(rng) * s.h);
    const int rw = 5 + static_cast<int>(U(rng) * s.w / 4), rh = 5 + static_cast<int>(U(rng) * s.h / 4);
    const double v = 0.03 + 0.4 * U(rng);
    for (int y = y0; y < std::min(s.h, y0 + rh); ++y)
      for (int x = x0; x < std::min(s.w, x0 + rw); ++x)
        for (int c = 0; c < 3; ++c) im.at(x, y, c) = static_cast<float>(v * (0.8 + 0.2 * c));
  }
  auto disk = [&](double cx, double cy, double r, auto shade) {
    for (int y = std::max(0, int(cy - r) - 1); y <= std::min(s.h - 1, int(cy + r) + 1); ++y)
      for (int x = std::max(0, int(cx - r) - 1); x <= std::min(s.w - 1, int(cx + r) + 1); ++x) {
        float acc[3] = {0, 0, 0};
        int n = 0;
        for (int sy = 0; sy < 4; ++sy)
          for (int sx = 0; sx < 4; ++sx) {
            const double px = x + (sx + 0.5) / 4, py = y + (sy + 0.5) / 4;
            const DiskPoint p{(px - cx) / r, (cy - py) / r};
            if (p.a * p.a + p.b * p.b > 1) continue;
            float rgb[3];
            shade(p, rgb);
            for (int c = 0; c < 3; ++c) acc[c] += rgb[c];
            ++n;
          }
        if (n == 0) continue;
        for (int c = 0; c < 3; ++c) im.at(x, y, c) = acc[c] / 16 + im.at(x, y, c) * (16 - n) / 16;
      }
  };
  disk(s.cx, s.cy, s.r, [](DiskPoint p, float* rgb) {
    environment(ball_direction(p), rgb);
    for (int c = 0; c < 3; ++c) rgb[c] *= 0.75f;  // chrome reflects ~75 %
  });
  if (s.decoys) {
    const double dx = s.cx < s.w / 2 ? s.w * 0.75 : s.w * 0.25;
    disk(dx, s.h * 0.3, s.r * 0.8, [](DiskPoint p, float* rgb) {  // a matte ball lit from above
      const double n_dot_l = std::max(0.0, 0.5 * p.b + 0.7 * std::sqrt(std::max(0.0, 1 - p.a * p.a - p.b * p.b)));
      rgb[0] = rgb[1] = rgb[2] = static_cast<float>(0.1 + 0.6 * n_dot_l);
    });
    disk(dx, s.h * 0.75, s.r * 0.6, [](DiskPoint p, float* rgb) {  // a washer: bright ring
      const double rho = std::hypot(p.a, p.b);
      rgb[0] = rgb[1] = rgb[2] = rho > 0.6 ? 0.9f : 0.1f;
    });
  }
  if (s.occlude) {
    const int x0 = static_cast<int>(s.cx + 0.55 * s.r);
    for (int y = 0; y < s.h; ++y)
      for (int x = x0; x < std::min(s.w, x0 + static_cast<int>(s.r)); ++x)
        for (int c = 0; c < 3; ++c) im.at(x, y, c) = 0.08f;
  }
  std::normal_distribution<double> N(0, 1);
  for (float& v : im.data) {
    double x = v + s.noise * N(rng);
    if (!s.hdr) x = std::round(255.0 * std::pow(std::clamp(x, 0.0, 1.0), 1 / 2.2));
    v = static_cast<float>(x);
  }
  return im;
}

struct Errors {
  double pos_px = 0, radius_pct = 0, confidence = 0;
  bool found = false;
};

Errors detect(const Scene& s) {
  const BallSearch found = find_mirror_ball(render(s));
  Errors e;
  if (found.candidates.empty()) return e;
  const BallCircle& b = found.candidates.front();
  e.found = true;
  e.pos_px = std::hypot(b.cx - s.cx, b.cy - s.cy);
  e.radius_pct = 100 * std::abs(b.r - s.r) / s.r;
  e.confidence = b.confidence;
  return e;
}

}  // namespace

// Stated accuracy (README "Light probes"): position within 1 px and radius within 1.5 % on
// clean and noisy balls of r >= 12 px; within 1.5 px / 3 % when a quarter of the rim is hidden.
TEST_CASE("ball_detect: sizes and positions, clutter, 8-bit and HDR") {
  double worst_pos = 0, worst_r = 0, lowest_conf = 1;
  int cases = 0;
  for (const double r : {12.0, 25.0, 50.0, 100.0})
    for (const int where : {0, 1, 2, 3}) {
      Scene s;
      s.r = r;
      s.seed = static_cast<unsigned>(10 * r + where);
      s.hdr = where % 2 == 1;
      const double m = r + 2;
      s.cx = where == 0 ? s.w / 2.0 + 0.3 : where == 1 ? m + 0.7 : where == 2 ? s.w - m - 0.2 : s.w / 3.0;
      s.cy = where == 0 ? s.h / 2.0 + 0.6 : where == 1 ? m + 0.1 : where == 2 ? s.h - m - 0.4 : s.h / 2.0 - 0.3;
      if (2 * r + 4 > s.h) continue;
      const Errors e = detect(s);
      INFO("r " << r << " where " << where);
      REQUIRE(e.found);
      CHECK(e.pos_px <= 1.0);
      CHECK(e.radius_pct <= 1.5);
      CHECK(e.confidence >= kConvincingBall);
      worst_pos = std::max(worst_pos, e.pos_px), worst_r = std::max(worst_r, e.radius_pct);
      lowest_conf = std::min(lowest_conf, e.confidence);
      ++cases;
    }
  MESSAGE("clean: " << cases << " balls, worst position " << worst_pos << " px, radius " << worst_r
                    << " %, lowest confidence " << lowest_conf);
}

TEST_CASE("ball_detect: noise, occlusion, decoys") {
  SUBCASE("noise sigma 0.03 (about 8 codes at mid grey)") {
    Scene s;
    s.noise = 0.03;
    s.r = 40;
    s.cx = 110.4, s.cy = 130.8;
    const Errors e = detect(s);
    REQUIRE(e.found);
    MESSAGE("noise: position " << e.pos_px << " px, radius " << e.radius_pct << " %, confidence " << e.confidence);
    CHECK(e.pos_px <= 1.0);
    CHECK(e.radius_pct <= 1.5);
    CHECK(e.confidence >= kConvincingBall);
  }
  SUBCASE("a quarter of the rim hidden by a bar") {
    Scene s;
    s.occlude = true;
    s.r = 60;
    s.cx = 130.2, s.cy = 118.7;
    const Errors e = detect(s);
    REQUIRE(e.found);
    MESSAGE("occluded: position " << e.pos_px << " px, radius " << e.radius_pct << " %, confidence " << e.confidence);
    CHECK(e.pos_px <= 1.5);
    CHECK(e.radius_pct <= 3.0);
    CHECK(e.confidence >= kConvincingBall);
  }
  SUBCASE("a matte ball and a washer elsewhere rank below the chrome ball") {
    Scene s;
    s.decoys = true;
    s.clutter = 10;
    s.r = 40;
    s.cx = 90.5, s.cy = 140.2;
    const BallSearch found = find_mirror_ball(render(s));
    REQUIRE(found.candidates.size() >= 2);
    const BallCircle& b = found.candidates.front();
    MESSAGE("decoys: best " << b.cx << "," << b.cy << " r " << b.r << " conf " << b.confidence
                            << "; next conf " << found.candidates[1].confidence);
    CHECK(std::hypot(b.cx - s.cx, b.cy - s.cy) <= 0.5);
    CHECK(b.confidence >= kConvincingBall);
    // Both decoys are circles with a clean rim, so they can be convincing too; the chrome ball's
    // detail and highlight must still put it first, by a margin.
    CHECK(found.candidates[1].confidence < 0.95 * b.confidence);
  }
}

TEST_CASE("ball_detect: no ball gives no convincing candidate") {
  Scene s;
  s.r = 0.001;  // nothing drawn
  s.clutter = 40;
  const BallSearch found = find_mirror_ball(render(s));
  for (const BallCircle& c : found.candidates) CHECK(c.confidence < kConvincingBall);
  if (!found.candidates.empty()) MESSAGE("no ball: best confidence " << found.candidates.front().confidence);
  CHECK(find_mirror_ball(Image(4, 4, 3)).candidates.empty());
  CHECK(find_mirror_ball(Image(64, 48, 3, 0.5f)).candidates.empty());
}

