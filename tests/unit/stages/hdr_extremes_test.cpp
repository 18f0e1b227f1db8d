// Numerical extremes of the merge and the calibration: one bracket, brackets 1 and 8 stops
// apart, pixels clipped or dark in every bracket, 16-bit inputs, exposures out of order. The
// truth is the radiance the brackets were rendered from (a gamma or linear camera here).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "base/error.h"
#include "math/response_calibrate.h"
#include "stages/hdr_merge.h"

using namespace relight;
using namespace relight::stages;

namespace {

// Brackets of `truth` through code = X^(1/2.2), quantised to `levels` codes (255 or 65535).
std::vector<Image> render(const Image& truth, const std::vector<double>& ex, double levels) {
  std::vector<Image> out;
  for (double e : ex) {
    Image b(truth.width, truth.height, 3);
    for (std::size_t i = 0; i < b.data.size(); ++i)
      b.data[i] = static_cast<float>(
          std::round(levels * std::pow(std::min(1.0, truth.data[i] * e), 1 / 2.2)) / levels);
    out.push_back(std::move(b));
  }
  return out;
}

Image strip(std::vector<double> values) {
  Image im(static_cast<int>(values.size()), 1, 3);
  for (std::size_t i = 0; i < values.size(); ++i)
    for (int c = 0; c < 3; ++c) im.at(static_cast<int>(i), 0, c) = static_cast<float>(values[i]);
  return im;
}

HdrMergeResult merge(const std::vector<Image>& im, const std::vector<double>& ex) {
  std::vector<HdrBracket> br;
  for (std::size_t k = 0; k < im.size(); ++k) br.push_back({&im[k], ex[k]});
  HdrMergeOptions o;
  o.response = {math::ResponseCurve::gamma, 2.2, {}};
  return merge_hdr(br, o);
}

void check_finite(const HdrMergeResult& r) {
  for (float v : r.radiance.data) CHECK(std::isfinite(v));
  for (float v : r.confidence.data) CHECK(std::isfinite(v));
}

}  // namespace

TEST_CASE("a single bracket merges to its own linear values") {
  const Image truth = strip({0.01, 0.1, 0.5, 0.9});
  const auto r = merge(render(truth, {1.0}, 255), {1.0});
  check_finite(r);
  for (int i = 1; i < 4; ++i) CHECK(r.radiance.at(i, 0, 1) == doctest::Approx(truth.at(i, 0, 1)).epsilon(0.03));
}

TEST_CASE("brackets one stop apart and eight stops apart") {
  const Image truth = strip({1e-3, 1e-2, 0.1, 0.5, 2.0, 20.0, 100.0});
  const auto one = merge(render(truth, {0.25, 0.5, 1.0, 2.0}, 255), {0.25, 0.5, 1.0, 2.0});
  check_finite(one);
  for (int i = 1; i <= 4; ++i)
    CHECK(one.radiance.at(i, 0, 0) == doctest::Approx(truth.at(i, 0, 0)).epsilon(0.04));
  // 8 stops apart: 1/256 and 1; radiance 0.1 .. 100 is well exposed in one of the two.
  const auto eight = merge(render(truth, {1.0 / 256, 1.0}, 255), {1.0 / 256, 1.0});
  check_finite(eight);
  for (int i = 2; i <= 6; ++i)
    CHECK(eight.radiance.at(i, 0, 0) == doctest::Approx(truth.at(i, 0, 0)).epsilon(0.1));
}

TEST_CASE("brackets 80 stops apart: the short one still weighs (its t^2 factor is not 0)") {
  // (2^-80)^2 is below the smallest float: without a floor the short bracket's weight would be
  // 0 and a pixel only it exposes would come out flagged as clipped.
  const double s = std::ldexp(1.0, -80);
  const Image truth = strip({0.3, 0.3 / s});
  const auto r = merge(render(truth, {s, 1.0}, 255), {s, 1.0});
  check_finite(r);
  CHECK(r.radiance.at(0, 0, 0) == doctest::Approx(0.3).epsilon(0.03));
  CHECK(r.radiance.at(1, 0, 0) == doctest::Approx(0.3 / s).epsilon(0.03));
  CHECK(r.flags.at(1, 0) == 0.0f);
  CHECK(r.confidence.at(1, 0) > 0.5f);
}

TEST_CASE("a pixel clipped in every bracket is flagged and bright, one dark everywhere flagged") {
  const Image truth = strip({1e-9, 0.3, 1e9});
  const std::vector<double> ex = {0.5, 1.0, 2.0};
  const auto r = merge(render(truth, ex, 255), ex);
  check_finite(r);
  CHECK((static_cast<int>(r.flags.at(2, 0)) & kHdrSaturated) != 0);
  // Never silently black: the shortest exposure's clipped value, 1 / 0.5.
  CHECK(r.radiance.at(2, 0, 0) == doctest::Approx(2.0));
  CHECK(r.confidence.at(2, 0) == 0.0f);
  CHECK((static_cast<int>(r.flags.at(0, 0)) & kHdrDark) != 0);
  CHECK(r.radiance.at(0, 0, 0) >= 0.0f);
  CHECK(r.radiance.at(0, 0, 0) < 1e-4f);
  CHECK(r.flags.at(1, 0) == 0.0f);
  CHECK(r.saturated == 1);
  CHECK(r.dark == 1);
}

TEST_CASE("16-bit inputs keep their precision (no 8-bit rounding in the tables)") {
  const Image truth = strip({0.0101, 0.0102, 0.0103, 0.2});
  const auto r = merge(render(truth, {1.0}, 65535), {1.0});
  for (int i = 0; i < 4; ++i)
    CHECK(r.radiance.at(i, 0, 0) == doctest::Approx(truth.at(i, 0, 0)).epsilon(0.002));
  // The three near values stay distinct (8 bits would merge them into one code).
  CHECK(r.radiance.at(0, 0, 0) < r.radiance.at(1, 0, 0));
  CHECK(r.radiance.at(1, 0, 0) < r.radiance.at(2, 0, 0));
}

TEST_CASE("an exposure list out of order gives the same merge and the same calibration") {
  Image truth(32, 16, 3);
  for (std::size_t i = 0; i < truth.data.size(); ++i)
    truth.data[i] = static_cast<float>(std::pow(10.0, -2.0 + 3.0 * static_cast<double>(i % 509) / 508.0));
  const std::vector<double> sorted = {0.125, 0.5, 2.0}, shuffled = {2.0, 0.125, 0.5};
  const auto a = merge(render(truth, sorted, 255), sorted);
  const auto b = merge(render(truth, shuffled, 255), shuffled);
  for (std::size_t i = 0; i < a.radiance.data.size(); ++i)
    CHECK(a.radiance.data[i] == doctest::Approx(b.radiance.data[i]).epsilon(1e-5));
  const auto ia = render(truth, sorted, 255), ib = render(truth, shuffled, 255);
  math::BracketSet sa{{&ia[0], &ia[1], &ia[2]}, sorted, nullptr};
  math::BracketSet sb{{&ib[0], &ib[1], &ib[2]}, shuffled, nullptr};
  math::CalibrateOptions co;
  co.solver = "debevec_malik";
  const auto ca = math::calibrate_camera_response({&sa, 1}, co);
  const auto cb = math::calibrate_camera_response({&sb, 1}, co);
  for (int z = 20; z < 236; ++z)
    CHECK(ca.response.log_table[1][static_cast<std::size_t>(z)] ==
          doctest::Approx(cb.response.log_table[1][static_cast<std::size_t>(z)]).epsilon(0.05));
}

TEST_CASE("calibrating from one bracket is a user error, never a silent curve") {
  const Image truth = strip({0.1, 0.2});
  const auto im = render(truth, {1.0}, 255);
  math::BracketSet s{{&im[0]}, {1.0}, nullptr};
  CHECK_THROWS_AS(math::calibrate_camera_response({&s, 1}, {}), UserError);
}
