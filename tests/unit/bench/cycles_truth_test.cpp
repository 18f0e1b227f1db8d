// The error measures of `bench accuracy` (bench/cycles_truth.h): relative RMSE inside the
// object mask, the best global scale, the brightness, and the basis's NNLS limit.
#include "bench/cycles_truth.h"

#include <doctest/doctest.h>

#include <cmath>

using namespace relight;
using bench::cycles::Truth;

namespace {

Image ramp(float a, float b) {  // 4x2 RGB, pixel value a + b (x + 2 y) in every channel
  Image im(4, 2, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = a + b * static_cast<float>(x + 2 * y) + 0.1f * c;
  return im;
}

Truth truth_of(std::vector<Image> frames, double linear_scale = 1.0) {
  Truth t;
  t.mask = Image(4, 2, 1, 1.0f);
  t.mask.at(0, 0) = 0.0f;  // one background pixel, ignored
  t.linear_scale = linear_scale;
  t.envs.push_back({"e", "e.hdr", std::move(frames)});
  return t;
}

}  // namespace

TEST_CASE("bench accuracy: the truth itself scores 0 with brightness 1, twice as bright scores 1") {
  const Truth t = truth_of({ramp(1, 1), ramp(2, 0.5f)}, 0.5);
  std::vector<Image> same = t.envs[0].frames;
  for (Image& f : same)
    for (float& v : f.data) v *= 0.5f;  // relit = linear_scale x truth
  const auto s = bench::cycles::score(same, t, 0);
  CHECK(s.absolute == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(s.brightness == doctest::Approx(1.0));
  std::vector<Image> twice = same;
  for (Image& f : twice)
    for (float& v : f.data) v *= 2.0f;
  twice[0].at(0, 0, 0) = 1e6f;  // outside the mask: no effect
  const auto d = bench::cycles::score(twice, t, 0);
  CHECK(d.absolute == doctest::Approx(1.0));
  CHECK(d.scaled == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(d.brightness == doctest::Approx(2.0));
}

TEST_CASE("bench accuracy: the basis limit is 0 when the truth is a non-negative combination") {
  const Image a = ramp(1, 0), b = ramp(0, 1);
  Image t0 = a, t1 = a;
  for (std::size_t q = 0; q < t0.data.size(); ++q) {
    t0.data[q] = 2.0f * a.data[q] + 0.5f * b.data[q];
    t1.data[q] = 3.0f * b.data[q];
  }
  const Truth t = truth_of({t0, t1});
  CHECK(bench::cycles::basis_limit({a, b}, t, 0) < 1e-6);
  // With a negative weight needed (t = a - b), NNLS cannot reach it: the limit is positive and
  // no worse than the best single image.
  Image neg = a;
  for (std::size_t q = 0; q < neg.data.size(); ++q) neg.data[q] = 3.0f * a.data[q] - b.data[q];
  const Truth tn = truth_of({neg});
  const double lim = bench::cycles::basis_limit({a, b}, tn, 0);
  CHECK(lim > 1e-3);
  CHECK(lim <= bench::cycles::basis_limit({a}, tn, 0) + 1e-9);
}

TEST_CASE("bench accuracy: the best scale, the mean ratio, and the limit's own brightness") {
  const Truth t = truth_of({ramp(1, 1)});
  std::vector<Image> half = t.envs[0].frames;
  for (Image& f : half)
    for (float& v : f.data) v *= 0.5f;
  const auto s = bench::cycles::score(half, t, 0);
  CHECK(s.best_scale == doctest::Approx(2.0));
  CHECK(s.mean_ratio == doctest::Approx(0.5));
  CHECK(s.brightness == doctest::Approx(0.5));
  // A basis that cannot reach the truth: its NNLS fit is a projection, so <p, t> = <p, p> and
  // its brightness is 1 - limit^2 (< 1: the best fit is darker than the truth by <f, t>).
  const Image a = ramp(1, 0);
  const auto lim = bench::cycles::basis_limit_score({a}, t, 0);
  CHECK(lim.absolute > 0.1);
  CHECK(lim.brightness == doctest::Approx(1.0 - lim.absolute * lim.absolute).epsilon(1e-6));
  CHECK(lim.brightness < 0.99);
  CHECK(lim.absolute == doctest::Approx(bench::cycles::basis_limit({a}, t, 0)));
}
