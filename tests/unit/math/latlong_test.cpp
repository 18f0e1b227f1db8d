// Pins the lat-long conventions of DESIGN.md: pixel centres, phi/theta per pixel, the seam and
// the poles, solid angles summing to 4 pi, bilinear lookup, rotation about y, resampling.
#include "math/latlong.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace relight;
using namespace relight::math;

namespace {

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Map whose value at every pixel is f(pixel centre direction) (channels = 1).
template <typename F>
Image map_of(int w, int h, F f, int channels = 1) {
  Image m(w, h, channels);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      for (int c = 0; c < channels; ++c)
        m.at(i, j, c) = static_cast<float>(f(latlong_pixel_direction(i, j, w, h), c));
  return m;
}

Image random_map(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 10.0f);
  Image m(w, h, channels);
  for (float& v : m.data) v = u(rng);
  return m;
}

// A smooth positive test function of direction.
double smooth(Vec3 d, int c) {
  return 2.0 + 0.8 * d.x - 0.5 * d.y + 0.6 * d.z * d.x + 0.3 * c * d.y * d.y;
}

}  // namespace

TEST_CASE("latlong: pixel centres give phi = 2 pi u / W - pi, theta = pi v / H") {
  const int w = 16, h = 8;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const double phi = 2 * kPi * (i + 0.5) / w - kPi;
      const double theta = kPi * (j + 0.5) / h;
      const Vec3 d = latlong_pixel_direction(i, j, w, h);
      CHECK(std::abs(d.x - std::sin(theta) * std::sin(phi)) < 1e-14);
      CHECK(std::abs(d.y - std::cos(theta)) < 1e-14);
      CHECK(std::abs(d.z - std::sin(theta) * std::cos(phi)) < 1e-14);
    }
  }
  // Centre of the map is +z, the left and right edges -z, the top edge +y.
  const Vec3 c = direction_from_latlong_coord({w / 2.0, h / 2.0}, w, h);
  CHECK(std::abs(c.z - 1.0) < 1e-15);
  CHECK(direction_from_latlong_coord({0.0, h / 2.0}, w, h).z == doctest::Approx(-1.0));
  CHECK(direction_from_latlong_coord({double(w), h / 2.0}, w, h).z == doctest::Approx(-1.0));
  CHECK(direction_from_latlong_coord({3.0, 0.0}, w, h).y == doctest::Approx(1.0));
  // +x is at phi = pi/2: three quarters across.
  CHECK(direction_from_latlong_coord({0.75 * w, h / 2.0}, w, h).x == doctest::Approx(1.0));
}

TEST_CASE("latlong: direction -> coordinate inverts coordinate -> direction") {
  const int w = 64, h = 32;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const LatLongCoord c =
          latlong_coord_from_direction(latlong_pixel_direction(i, j, w, h), w, h);
      CHECK(std::abs(c.u - (i + 0.5)) < 1e-9);
      CHECK(std::abs(c.v - (j + 0.5)) < 1e-9);
      const LatLongPixel p =
          latlong_pixel_from_direction(latlong_pixel_direction(i, j, w, h), w, h);
      CHECK(p.i == i);
      CHECK(p.j == j);
    }
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uu(0.0, w), vv(0.0, h);
  for (int k = 0; k < 500; ++k) {
    const LatLongCoord c{uu(rng), vv(rng)};
    const LatLongCoord back =
        latlong_coord_from_direction(direction_from_latlong_coord(c, w, h), w, h);
    CHECK(std::abs(back.u - c.u) < 1e-9);
    CHECK(std::abs(back.v - c.v) < 1e-9);
  }
}

TEST_CASE("latlong: the seam (phi = +-pi) and the poles land on edge pixels") {
  const int w = 64, h = 32;
  // -z exactly: phi = +pi is the same meridian as -pi: u = 0, column 0.
  const LatLongCoord seam = latlong_coord_from_direction({0, 0, -1}, w, h);
  CHECK(seam.u == 0.0);
  CHECK(seam.v == doctest::Approx(h / 2.0));
  CHECK(latlong_pixel_from_direction({0, 0, -1}, w, h).i == 0);
  // Just on the -x side (phi slightly above -pi): column 0; +x side (phi below +pi): W-1.
  CHECK(latlong_pixel_from_direction({-1e-6, 0, -1}, w, h).i == 0);
  CHECK(latlong_pixel_from_direction({1e-6, 0, -1}, w, h).i == w - 1);
  CHECK(latlong_coord_from_direction({1e-6, 0, -1}, w, h).u < w);
  // Poles map to the top / bottom rows, whatever x and z are.
  CHECK(latlong_pixel_from_direction({0, 1, 0}, w, h).j == 0);
  CHECK(latlong_pixel_from_direction({0, -1, 0}, w, h).j == h - 1);
  CHECK(latlong_coord_from_direction({0, 1, 0}, w, h).v == 0.0);
  CHECK(latlong_coord_from_direction({0, -1, 0}, w, h).v == doctest::Approx(double(h)));
  CHECK(latlong_pixel_from_direction({1e-12, 1, -1e-12}, w, h).j == 0);
}

TEST_CASE("latlong: exact pixel solid angles sum to 4 pi, the midpoint rule does not at 64x32") {
  for (auto [w, h] : {std::pair{64, 32}, std::pair{2048, 1024}, std::pair{7, 5}}) {
    double exact = 0.0, midpoint = 0.0;
    for (int j = 0; j < h; ++j) {
      exact += w * latlong_pixel_solid_angle(j, w, h);
      midpoint += w * latlong_pixel_solid_angle_midpoint(j, w, h);
      // The exact one is the sin-theta formula times one constant per map.
      const double k = std::sin(kPi / (2 * h)) / (kPi / (2 * h));
      CHECK(rel(latlong_pixel_solid_angle(j, w, h),
                k * latlong_pixel_solid_angle_midpoint(j, w, h)) < 1e-9);
    }
    CHECK(rel(exact, 4 * kPi) < 1e-6);
    // The midpoint sum is 4 pi x / sin x with x = pi / 2H (a closed form).
    const double x = kPi / (2 * h);
    CHECK(rel(midpoint, 4 * kPi * x / std::sin(x)) < 1e-9);
    if (h == 32) CHECK(rel(midpoint, 4 * kPi) > 1e-4);  // why the exact form is the one used
  }
  const std::vector<double> rows = latlong_row_solid_angles(8, 4);
  REQUIRE(rows.size() == 4);
  CHECK(rows[0] == doctest::Approx((1.0 - std::cos(kPi / 4)) * 2 * kPi / 8));
}

TEST_CASE("latlong: integrated energy matches closed forms") {
  // Constant 1: 4 pi. Clamped cosine about +y: pi (irradiance of a uniform sky).
  const Image one = map_of(64, 32, [](Vec3, int) { return 1.0; });
  CHECK(rel(latlong_energy(one)[0], 4 * kPi) < 1e-6);
  const Image cosine = map_of(256, 128, [](Vec3 d, int) { return std::max(0.0, d.y); });
  CHECK(rel(latlong_energy(cosine)[0], kPi) < 1e-4);
  // x^2 integrates to 4 pi / 3.
  const Image xx = map_of(256, 128, [](Vec3 d, int) { return d.x * d.x; });
  CHECK(rel(latlong_energy(xx)[0], 4 * kPi / 3) < 1e-4);
}

TEST_CASE("latlong: bilinear lookup hits pixel values at centres, wraps in phi, clamps in theta") {
  const int w = 8, h = 4;
  Image m(w, h, 2);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      m.at(i, j, 0) = static_cast<float>(i);
      m.at(i, j, 1) = static_cast<float>(10 * j);
    }
  float out[2];
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      sample_latlong(m, latlong_pixel_direction(i, j, w, h), out);
      CHECK(out[0] == doctest::Approx(i).epsilon(1e-6));
      CHECK(out[1] == doctest::Approx(10 * j).epsilon(1e-6));
    }
  // Midway between centres: the mean.
  sample_latlong_at(m, {3.0, 1.0}, out);
  CHECK(out[0] == doctest::Approx(2.5));
  CHECK(out[1] == doctest::Approx(5.0));
  // The seam u = 0 is midway between column W-1 (7) and column 0 (0): wrap gives 3.5.
  sample_latlong(m, {0, 0, -1}, out);
  CHECK(out[0] == doctest::Approx(3.5));
  sample_latlong_at(m, {7.75, 2.0}, out);
  CHECK(out[0] == doctest::Approx(0.25 * 0 + 0.75 * 7 + 0.0 * 0).epsilon(1e-6));
  // Above the first row's centre and at the pole the first row is used (clamp).
  sample_latlong(m, {0, 1, 0}, out);
  CHECK(out[1] == 0.0f);
  sample_latlong(m, {0, -1, 0}, out);
  CHECK(out[1] == doctest::Approx(30.0));
}

TEST_CASE("latlong: rotation about y: 2 pi is identity, a then b is a + b, energy kept") {
  const int w = 64, h = 32;
  const Image m = map_of(w, h, smooth, 3);
  const Image r = random_map(w, h, 3, 11);
  // 2 pi (and -4 pi) is the identity, bit for bit.
  CHECK(rotate_latlong_y(r, 2 * kPi).data == r.data);
  CHECK(rotate_latlong_y(r, -4 * kPi).data == r.data);
  // The sense: L_a(theta, phi) = L(theta, phi - a): content moves toward larger phi.
  Image spot(w, h, 1);
  spot.at(32, 10) = 1.0f;  // phi of column 32 centre
  const Image moved = rotate_latlong_y(spot, 2 * kPi * 5 / w);
  CHECK(moved.at(37, 10) == 1.0f);
  CHECK(latlong_energy(moved)[0] == doctest::Approx(latlong_energy(spot)[0]));
  // Integer shifts compose exactly.
  const double p = 2 * kPi / w;
  CHECK(rotate_latlong_y(rotate_latlong_y(r, 3 * p), 7 * p).data ==
        rotate_latlong_y(r, 10 * p).data);
  CHECK(rotate_latlong_y(rotate_latlong_y(r, -3 * p), 3 * p).data == r.data);
  // Fractional angles compose within interpolation error on a smooth map.
  const Image ab = rotate_latlong_y(rotate_latlong_y(m, 0.37), 1.91);
  const Image sum = rotate_latlong_y(m, 0.37 + 1.91);
  double worst = 0.0;
  for (std::size_t k = 0; k < ab.data.size(); ++k)
    worst = std::max(worst, double(std::abs(ab.data[k] - sum.data[k])));
  CHECK(worst < 5e-3);  // the map's values are ~1..3
  CHECK(worst > 0.0);   // (fractional shifts do interpolate)
  // Rotated map agrees with the analytic rotated function L(R_{-a} d).
  const double a = 0.8;
  const Image ra = rotate_latlong_y(m, a);
  const Image truth = map_of(
      w, h, [&](Vec3 d, int c) { return smooth(rotate_y(d, -a), c); }, 3);
  worst = 0.0;
  for (std::size_t k = 0; k < ra.data.size(); ++k)
    worst = std::max(worst, double(std::abs(ra.data[k] - truth.data[k])));
  CHECK(worst < 5e-3);
  // Energy is preserved for any angle.
  const std::vector<double> e0 = latlong_energy(r);
  for (double angle : {0.1, 1.234, -2.0, 3.3, 100.0}) {
    const std::vector<double> e = latlong_energy(rotate_latlong_y(r, angle));
    for (int c = 0; c < 3; ++c) CHECK(rel(e[c], e0[c]) < 1e-4);
  }
}

TEST_CASE("latlong: resampling keeps the energy and the content, at any ratio") {
  const Image r = random_map(96, 48, 3, 5);
  const Image s = map_of(96, 48, smooth, 3);
  const std::vector<double> er = latlong_energy(r);
  for (auto [w, h] :
       {std::pair{48, 24}, std::pair{32, 16}, std::pair{37, 19}, std::pair{70, 35},
        std::pair{96, 48}, std::pair{128, 64}, std::pair{150, 71}, std::pair{13, 60}}) {
    INFO(w << "x" << h);
    const Image out = resample_latlong(r, w, h);
    REQUIRE(out.width == w);
    REQUIRE(out.height == h);
    const std::vector<double> e = latlong_energy(out);
    for (int c = 0; c < 3; ++c) CHECK(rel(e[c], er[c]) < 1e-4);
    // The content is right too (renormalisation alone cannot fake this): a smooth map matches
    // the function evaluated at the new pixel centres.
    const Image so = resample_latlong(s, w, h);
    const Image truth = map_of(w, h, smooth, 3);
    double worst = 0.0;
    for (std::size_t k = 0; k < so.data.size(); ++k)
      worst = std::max(worst, double(std::abs(so.data[k] - truth.data[k])));
    CHECK(worst < 0.05);
  }
  // Shrinking: a constant stays the same constant, no renormalisation needed.
  const Image one = map_of(90, 45, [](Vec3, int) { return 1.0; });
  const Image small = resample_latlong(one, 34, 17);
  for (float v : small.data) CHECK(v == doctest::Approx(1.0f).epsilon(1e-5));
  // Box filter is exact where cells nest: 4x2 -> 2x1 is the solid-angle-weighted mean.
  Image tiny(4, 2, 1);
  tiny.data = {1, 2, 3, 4, 5, 6, 7, 8};
  const Image one_px = resample_latlong(tiny, 2, 1);
  CHECK(one_px.at(0, 0) == doctest::Approx((1 + 2 + 5 + 6) / 4.0));
  CHECK(one_px.at(1, 0) == doctest::Approx((3 + 4 + 7 + 8) / 4.0));
}
