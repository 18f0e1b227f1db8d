// The object-image resize behind render.image_scale: the exact box filter keeps constants and
// radiant energy (also for odd sizes and non-integer factors), agrees with a brute-force
// integral of the piecewise-constant image, scale 1 is the identity bit for bit; bilinear
// upsampling reproduces linear ramps and keeps constants.
#include "math/resize.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

using namespace relight;
using namespace relight::math;

namespace {

Image random_image(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 10.0f);
  Image im(w, h, channels);
  for (float& v : im.data) v = u(rng);
  return im;
}

double channel_sum(const Image& im, int c) {
  double s = 0;
  for (std::size_t q = 0; q < im.pixel_count(); ++q) s += im.data[q * im.channels + c];
  return s;
}

// The mean of the piecewise-constant image over [x0, x1) x [y0, y1), by sampling it on a fine
// grid (n x n samples per output pixel): an independent check of the overlap weights, exact
// when n makes every input pixel edge fall on a sample edge.
double brute_mean(const Image& im, int c, double x0, double x1, double y0, double y1, int n) {
  double s = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = x0 + (i + 0.5) * (x1 - x0) / n, y = y0 + (j + 0.5) * (y1 - y0) / n;
      s += im.at(static_cast<int>(x), static_cast<int>(y), c);
    }
  return s / (static_cast<double>(n) * n);
}

}  // namespace

TEST_CASE("scaled_extent rounds and never reaches 0") {
  CHECK(scaled_extent(64, 0.5) == 32);
  CHECK(scaled_extent(65, 0.5) == 33);
  CHECK(scaled_extent(48, 0.25) == 12);
  CHECK(scaled_extent(97, 1.0) == 97);
  CHECK(scaled_extent(3, 0.01) == 1);
  CHECK(scaled_extent(1312, 0.3) == 394);
}

TEST_CASE("area resize keeps a constant image constant, also odd sizes and odd factors") {
  for (auto [w, h, ow, oh] : {std::array<int, 4>{64, 48, 32, 24},
                              {65, 47, 33, 24},
                              {37, 29, 10, 7},
                              {5, 3, 1, 1},
                              {100, 1, 33, 1}}) {
    Image im(w, h, 3);
    for (std::size_t q = 0; q < im.pixel_count(); ++q) {
      im.data[q * 3] = 0.25f;
      im.data[q * 3 + 1] = 3.5f;
      im.data[q * 3 + 2] = 1234.0f;
    }
    const Image out = resize_area(im, ow, oh);
    REQUIRE(out.width == ow);
    REQUIRE(out.height == oh);
    REQUIRE(out.channels == 3);
    for (std::size_t q = 0; q < out.pixel_count(); ++q) {
      CHECK(out.data[q * 3] == doctest::Approx(0.25).epsilon(1e-6));
      CHECK(out.data[q * 3 + 1] == doctest::Approx(3.5).epsilon(1e-6));
      CHECK(out.data[q * 3 + 2] == doctest::Approx(1234.0).epsilon(1e-6));
    }
  }
}

TEST_CASE("area resize preserves total energy: sum(out) (W/w) (H/h) = sum(in)") {
  for (auto [w, h, ow, oh] : {std::array<int, 4>{64, 48, 32, 24},
                              {65, 47, 33, 24},
                              {37, 29, 10, 7},
                              {128, 96, 32, 24},
                              {7, 5, 2, 2}}) {
    const Image im = random_image(w, h, 3, static_cast<unsigned>(w * 1000 + h));
    const Image out = resize_area(im, ow, oh);
    const double area = static_cast<double>(w) / ow * static_cast<double>(h) / oh;
    for (int c = 0; c < 3; ++c)
      CHECK(channel_sum(out, c) * area == doctest::Approx(channel_sum(im, c)).epsilon(1e-6));
  }
}

TEST_CASE("area resize: each output pixel is the mean over its exact footprint") {
  const Image im = random_image(13, 11, 1, 7);
  const int ow = 5, oh = 4;  // non-integer factors 2.6 and 2.75: partial pixels at every edge
  const Image out = resize_area(im, ow, oh);
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      const double x0 = x * 13.0 / ow, x1 = (x + 1) * 13.0 / ow;
      const double y0 = y * 11.0 / oh, y1 = (y + 1) * 11.0 / oh;
      // 286 = 2 x 11 x 13 samples per axis put sample edges on every input pixel edge: exact.
      CHECK(out.at(x, y) == doctest::Approx(brute_mean(im, 0, x0, x1, y0, y1, 286)).epsilon(1e-5));
    }
  // Factor 2 on an even image: exactly the mean of each 2x2 block.
  const Image even = random_image(8, 6, 1, 9);
  const Image half = scale_area(even, 0.5);
  REQUIRE(half.width == 4);
  REQUIRE(half.height == 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      const double m = (even.at(2 * x, 2 * y) + even.at(2 * x + 1, 2 * y) +
                        even.at(2 * x, 2 * y + 1) + even.at(2 * x + 1, 2 * y + 1)) /
                       4.0;
      CHECK(half.at(x, y) == doctest::Approx(m).epsilon(1e-6));
    }
}

TEST_CASE("scale 1 (and resizing to the same size) is the identity, bit for bit") {
  Image im = random_image(33, 17, 4, 3);
  im.attributes["relight:test"] = "kept";
  const Image same = scale_area(im, 1.0);
  REQUIRE(same.width == 33);
  REQUIRE(same.height == 17);
  CHECK(std::memcmp(same.data.data(), im.data.data(), im.data.size() * sizeof(float)) == 0);
  CHECK(same.attributes.at("relight:test") == "kept");
  const Image lin = resize_bilinear(im, 33, 17);
  CHECK(std::memcmp(lin.data.data(), im.data.data(), im.data.size() * sizeof(float)) == 0);
  const Image area = resize_area(im, 33, 17);
  CHECK(std::memcmp(area.data.data(), im.data.data(), im.data.size() * sizeof(float)) == 0);
}

TEST_CASE("a mask reduced by the area filter holds each pixel's coverage") {
  // A 1-pixel-wide object column at x = 3 of an 8x4 mask: at scale 0.5 the output column 1
  // (input columns 2 and 3) has coverage 0.5, every other pixel 0.
  Image mask(8, 4, 1, 0.0f);
  for (int y = 0; y < 4; ++y) mask.at(3, y) = 1.0f;
  const Image m = scale_area(mask, 0.5);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) CHECK(m.at(x, y) == doctest::Approx(x == 1 ? 0.5 : 0.0));
}

TEST_CASE("bilinear upsampling keeps constants and reproduces a linear ramp inside") {
  Image c(4, 3, 3, 2.5f);
  const Image cu = resize_bilinear(c, 8, 6);
  for (float v : cu.data) CHECK(v == doctest::Approx(2.5));
  // f(x) = x at pixel centres; upsampled 2x, output centre x' + 0.5 sits at input (x' + 0.5) / 2,
  // so output = (x' + 0.5) / 2 - 0.5 wherever that lies within [0, W - 1] (clamped outside).
  Image ramp(6, 2, 1);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 6; ++x) ramp.at(x, y) = static_cast<float>(x);
  const Image up = resize_bilinear(ramp, 12, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 12; ++x) {
      const double u = std::clamp((x + 0.5) / 2.0 - 0.5, 0.0, 5.0);
      CHECK(up.at(x, y) == doctest::Approx(u));
    }
  // Reducing the upsampled ramp by the area filter gives back the original (to rounding) away
  // from the clamped edges.
  const Image back = resize_area(up, 6, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 1; x < 5; ++x) CHECK(back.at(x, y) == doctest::Approx(x).epsilon(1e-6));
}
