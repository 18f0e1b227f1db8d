// Pins the mirror-ball and angular-map conventions of DESIGN.md and checks the unwrapping.
#include "math/probe.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

using namespace relight;
using namespace relight::math;

namespace {

void check_vec(Vec3 a, Vec3 b, double tol = 1e-12) {
  CHECK(std::abs(a.x - b.x) <= tol);
  CHECK(std::abs(a.y - b.y) <= tol);
  CHECK(std::abs(a.z - b.z) <= tol);
}

template <typename F>
Image map_of(int w, int h, F f, int channels = 1) {
  Image m(w, h, channels);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      for (int c = 0; c < channels; ++c)
        m.at(i, j, c) = static_cast<float>(f(latlong_pixel_direction(i, j, w, h), c));
  return m;
}

// Positive, smooth, but with enough structure to notice a flip or a shift of any axis.
double pattern(Vec3 d, int c) {
  return 3.0 + 0.9 * d.x + 0.6 * d.y * (c == 1 ? -1 : 1) + 0.4 * d.z + 0.3 * d.x * d.y +
         0.2 * std::sin(3 * d.x + c);
}

// An image whose channel 0 is the continuous x coordinate of each pixel centre and channel 1
// its y coordinate: bilinear interpolation reproduces them exactly, so a lookup reports where
// it read.
Image coordinate_image(int size) {
  Image im(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      im.at(x, y, 0) = static_cast<float>(x + 0.5);
      im.at(x, y, 1) = static_cast<float>(y + 0.5);
    }
  return im;
}

}  // namespace

TEST_CASE("probe: mirror ball shows r = 2 (n.v) n - v with the camera at +z") {
  check_vec(ball_direction({0, 0}), {0, 0, 1});   // centre reflects the camera
  check_vec(ball_direction({1, 0}), {0, 0, -1});  // rim: straight behind
  check_vec(ball_direction({0, -1}), {0, 0, -1});
  const double s = std::sqrt(0.5);                      // normal at 45 degrees
  check_vec(ball_direction({s, 0}), {1, 0, 0}, 1e-12);  // right of centre shows +x
  check_vec(ball_direction({0, s}), {0, 1, 0}, 1e-12);  // above centre shows +y (up)
  check_vec(ball_direction({-s, 0}), {-1, 0, 0}, 1e-12);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 1000; ++k) {
    const DiskPoint p{u(rng), u(rng)};
    if (p.a * p.a + p.b * p.b > 0.998) continue;
    const Vec3 d = ball_direction(p);
    CHECK(std::abs(length(d) - 1.0) < 1e-12);
    // Law of reflection: the angle from +z is twice the normal's.
    const double nz = std::sqrt(1 - p.a * p.a - p.b * p.b);
    CHECK(std::abs(angle_between(d, {0, 0, 1}) - 2 * std::acos(nz)) < 1e-9);
    const DiskPoint q = ball_point_from_direction(d);
    CHECK(std::abs(q.a - p.a) < 1e-9);
    CHECK(std::abs(q.b - p.b) < 1e-9);
  }
}

TEST_CASE("probe: angular map is Debevec's format, centre +z, rim -z") {
  check_vec(angular_direction({0, 0}), {0, 0, 1});
  check_vec(angular_direction({0.5, 0}), {1, 0, 0}, 1e-12);
  check_vec(angular_direction({0, 0.5}), {0, 1, 0}, 1e-12);
  check_vec(angular_direction({-1, 0}), {0, 0, -1}, 1e-12);
  std::mt19937 rng(2);
  std::normal_distribution<double> g;
  for (int k = 0; k < 1000; ++k) {
    const Vec3 d = normalize({g(rng), g(rng), g(rng)});
    // Debevec's inverse, quoted on pauldebevec.com/Probes: (u, v) = (Dx r, Dy r) with
    // r = (1/pi) acos(Dz) / sqrt(Dx^2 + Dy^2).
    const double r = std::acos(d.z) / kPi / std::hypot(d.x, d.y);
    const DiskPoint p = angular_point_from_direction(d);
    CHECK(std::abs(p.a - d.x * r) < 1e-9);
    CHECK(std::abs(p.b - d.y * r) < 1e-9);
    check_vec(angular_direction(p), d, 1e-9);
  }
}

TEST_CASE("probe: circles in pixel coordinates") {
  const Circle c = centred_circle(640, 480);
  CHECK(c.cx == 320.0);
  CHECK(c.cy == 240.0);
  CHECK(c.r == 240.0);
  CHECK(circle_inside_image(c, 640, 480));
  CHECK_FALSE(circle_inside_image({100, 100, 101}, 640, 480));
  CHECK(circle_inside_image({320.5, 240.5, 240}, 640, 480));  // half a pixel over: allowed
  CHECK_FALSE(circle_inside_image({320.5, 240.6, 240}, 640, 480));
  CHECK_FALSE(circle_inside_image({100, 100, 100.6}, 640, 480));
  CHECK_FALSE(circle_inside_image({600, 240, 50}, 640, 480));
  CHECK_FALSE(circle_inside_image({320, 240, 0}, 640, 480));
  CHECK_FALSE(circle_inside_image({320, 240, std::nan("")}, 640, 480));
  double x = 0, y = 0;
  image_coord_from_disk({32, 32, 16}, {0.5, 0.5}, x, y);  // b is up: y decreases
  CHECK(x == 40.0);
  CHECK(y == 24.0);
}

TEST_CASE("probe: known directions land at known ball and angular pixels") {
  // Unwrapping an image of its own pixel coordinates reports where each map pixel read.
  const int size = 64;
  const Image coords = coordinate_image(size);
  const Circle circle = centred_circle(size, size);
  const int w = 48, h = 24;
  const Image from_ball = latlong_from_ball(coords, circle, w);
  const Image from_angular = latlong_from_angular(coords, circle, w);
  REQUIRE(from_ball.width == w);
  REQUIRE(from_ball.height == h);
  int checked = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const Vec3 d = latlong_pixel_direction(i, j, w, h);
      const double gamma = angle_between(d, {0, 0, 1});  // angle from the camera axis
      const double q = std::hypot(d.x, d.y);
      if (q < 1e-9) continue;
      // Ball: the normal is half way, so the disk radius is sin(gamma / 2). Angular: gamma / pi.
      const double rb = std::sin(gamma / 2), ra = gamma / kPi;
      if (rb < 0.9) {
        CHECK(std::abs(from_ball.at(i, j, 0) - (32 + 32 * rb * d.x / q)) < 1e-3);
        CHECK(std::abs(from_ball.at(i, j, 1) - (32 - 32 * rb * d.y / q)) < 1e-3);
        ++checked;
      }
      if (ra < 0.9) {
        CHECK(std::abs(from_angular.at(i, j, 0) - (32 + 32 * ra * d.x / q)) < 1e-3);
        CHECK(std::abs(from_angular.at(i, j, 1) - (32 - 32 * ra * d.y / q)) < 1e-3);
      }
    }
  CHECK(checked > w * h / 2);
  // The pixel looking at +x (phi = pi/2, theta = pi/2) in a 6x3 map reads the ball at
  // (cx + r / sqrt 2, cy) and the angular map at (cx + r / 2, cy).
  CHECK(latlong_from_ball(coords, circle, 6).at(4, 1, 0) ==
        doctest::Approx(32 + 32 * std::sqrt(0.5)).epsilon(1e-5));
  CHECK(latlong_from_angular(coords, circle, 6).at(4, 1, 0) == doctest::Approx(48.0).epsilon(1e-5));
}

TEST_CASE("probe: pixels outside the disk are never read (Debevec's caption lives there)") {
  Image probe(40, 40, 3, 1.0f);
  const Circle circle = centred_circle(40, 40);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      const double dx = x + 0.5 - 20, dy = y + 0.5 - 20;
      if (dx * dx + dy * dy > 400) probe.at(x, y, 0) = probe.at(x, y, 1) = probe.at(x, y, 2) = 1e6f;
    }
  for (const Image& m :
       {latlong_from_angular(probe, circle, 64), latlong_from_ball(probe, circle, 64)})
    for (float v : m.data) CHECK(v == doctest::Approx(1.0f));
}

TEST_CASE("probe: a map rendered to a ball (or angular map) and unwrapped matches the map") {
  const int w = 128, h = 64;
  const Image map = map_of(w, h, pattern, 3);
  struct Case {
    std::string name;
    Image round_trip;
    double exclusion_deg;  // directions this close to -z (the rim) are not compared
    double tolerance;      // max relative error elsewhere
  };
  const Image ball = ball_from_latlong(map, 256);
  const Image angular = angular_from_latlong(map, 256);
  // Outside the disk: 0.
  CHECK(ball.at(0, 0, 0) == 0.0f);
  CHECK(ball.at(128, 128, 0) > 0.0f);
  Case cases[] = {
      {"ball", latlong_from_ball(ball, centred_circle(256, 256), w), 20.0, 0.005},
      {"angular", latlong_from_angular(angular, centred_circle(256, 256), w), 5.0, 0.005},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    double worst = 0.0;
    int compared = 0;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const Vec3 d = latlong_pixel_direction(i, j, w, h);
        if (angle_between(d, {0, 0, -1}) < c.exclusion_deg * kPi / 180) continue;
        ++compared;
        for (int k = 0; k < 3; ++k)
          worst = std::max(worst, std::abs(c.round_trip.at(i, j, k) - map.at(i, j, k)) /
                                      double(map.at(i, j, k)));
      }
    CHECK(compared > w * h * 3 / 4);
    CHECK(worst < c.tolerance);
  }
  // The rim really is worse for the ball (why it is excluded): measure near -z.
  double rim_worst = 0.0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const Vec3 d = latlong_pixel_direction(i, j, w, h);
      if (angle_between(d, {0, 0, -1}) > 10 * kPi / 180) continue;
      rim_worst =
          std::max(rim_worst, double(std::abs(cases[0].round_trip.at(i, j, 0) - map.at(i, j, 0))));
    }
  CHECK(rim_worst > 1e-3);
}
