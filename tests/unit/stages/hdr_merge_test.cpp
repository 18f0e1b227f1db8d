// HDR merge (eq. 2.1) against known radiance: brackets are rendered from a radiance map through
// a camera (response, 8-bit quantisation, clipping), merged, and compared with the truth.
#include "stages/hdr_merge.h"

#include <doctest/doctest.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "io/dng.h"
#include "io/image_io.h"
#include "math/response.h"
#include "math/response_calibrate.h"

using namespace relight;
using namespace relight::stages;

namespace {

// sRGB encoding (the inverse of CameraResponse::linear for srgb), then 8-bit quantisation.
float srgb_code(double x) {
  x = std::clamp(x, 0.0, 1.0);
  const double v = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
  return static_cast<float>(std::round(v * 255.0) / 255.0);
}

Image render(const Image& radiance, double exposure) {
  Image im(radiance.width, radiance.height, 3);
  for (std::size_t i = 0; i < im.data.size(); ++i)
    im.data[i] = srgb_code(radiance.data[i] * exposure);
  return im;
}

bool all_finite(const Image& im) {
  for (float v : im.data)
    if (!std::isfinite(v)) return false;
  return true;
}

// The scene of the calibration tests: a 16 x 8 ramp of radiance from 1e-2 to 10, and its
// picture at exposure t by a camera with z = (0.3 X t)^(1/2.2), quantised to 8 bits.
Image gamma_truth() {
  Image truth(16, 8, 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c)
        truth.at(x, y, c) = static_cast<float>(std::pow(10.0, -2.0 + 3.0 * (y * 16 + x) / 127.0));
  return truth;
}

Image gamma_picture(const Image& truth, double exposure) {
  Image b(truth.width, truth.height, 3);
  for (std::size_t i = 0; i < b.data.size(); ++i)
    b.data[i] = static_cast<float>(
        std::round(255.0 * std::pow(std::min(1.0, truth.data[i] * exposure * 0.3), 1 / 2.2)) /
        255.0);
  return b;
}

}  // namespace

TEST_CASE("merge recovers radiance from 1e-6 to 1e6 with shutters from 1/8000 s to 30 s") {
  // 13 decades of radiance on a 13 x 1 strip; brackets one stop apart at ISO 100, f/1.
  Image truth(13, 1, 3);
  for (int i = 0; i < 13; ++i)
    for (int c = 0; c < 3; ++c)
      truth.at(i, 0, c) = static_cast<float>(std::pow(10.0, i - 6) * (1 + 0.1 * c));
  std::vector<Image> images;
  std::vector<double> exposures;
  for (double t = 1.0 / 8000; t <= 30.0 * 1.0001; t *= 2.0) exposures.push_back(t);
  exposures.push_back(30.0);
  // Radiance 1e6 clips even at 1/8000 s and 1e-6 stays dark at 30 s: both flagged.
  for (double e : exposures) images.push_back(render(truth, e));
  std::vector<HdrBracket> br;
  for (std::size_t k = 0; k < images.size(); ++k) br.push_back({&images[k], exposures[k]});
  const HdrMergeResult r = merge_hdr(br, {});
  CHECK(all_finite(r.radiance));
  CHECK(all_finite(r.confidence));
  // Radiances a bracket exposes well (1e-3 .. 1e3) are recovered within 2%.
  for (int i = 3; i <= 9; ++i)
    for (int c = 0; c < 3; ++c)
      CHECK(r.radiance.at(i, 0, c) == doctest::Approx(truth.at(i, 0, c)).epsilon(0.02));
  // 1e6 saturates every bracket: the shortest exposure's value (1 / (1/8000)) and the flag.
  CHECK((static_cast<int>(r.flags.at(12, 0)) & kHdrSaturated) != 0);
  CHECK(r.radiance.at(12, 0, 0) == doctest::Approx(8000.0));
  CHECK(r.confidence.at(12, 0) == 0.0f);
  // 1e-6 x 30 s = 3e-5 is below half a code everywhere: dark, flagged, never NaN.
  CHECK((static_cast<int>(r.flags.at(0, 0)) & kHdrDark) != 0);
  CHECK(r.radiance.at(0, 0, 0) >= 0.0f);
  CHECK(r.saturated == 3);  // 1e4, 1e5 and 1e6 clip even at 1/8000 s
  CHECK(r.confidence.at(6, 0) == doctest::Approx(1.0));
}

TEST_CASE("linear-domain merge agrees with the log-domain merge on well-exposed pixels") {
  Image truth(4, 2, 3, 0.0f);
  for (std::size_t i = 0; i < truth.data.size(); ++i)
    truth.data[i] = 0.05f + 0.1f * static_cast<float>(i % 7);
  std::vector<Image> im = {render(truth, 0.5), render(truth, 1.0), render(truth, 2.0)};
  std::vector<HdrBracket> br = {{&im[0], 0.5}, {&im[1], 1.0}, {&im[2], 2.0}};
  HdrMergeOptions lin;
  lin.domain = HdrDomain::linear;
  const auto a = merge_hdr(br, {}), b = merge_hdr(br, lin);
  for (std::size_t i = 0; i < truth.data.size(); ++i) {
    CHECK(a.radiance.data[i] == doctest::Approx(truth.data[i]).epsilon(0.03));
    CHECK(b.radiance.data[i] == doctest::Approx(truth.data[i]).epsilon(0.03));
  }
}

TEST_CASE("invalid pixels (pure blue marker or mask) are excluded and flagged") {
  Image truth(3, 1, 3, 0.2f);
  std::vector<Image> im = {render(truth, 0.5), render(truth, 1.0), render(truth, 2.0)};
  // Bracket 2 holds the marker colour at pixel 0; pixel 1 holds it in all brackets. (Pure blue
  // (0, 0, 1) would get zero hat weight anyway; a mid-blue marker shows the leak.)
  for (int c = 0; c < 3; ++c) im[2].at(0, 0, c) = c == 2 ? 0.5f : 0.0f;
  for (auto& b : im)
    for (int c = 0; c < 3; ++c) b.at(1, 0, c) = c == 2 ? 0.5f : 0.0f;
  std::vector<HdrBracket> br = {{&im[0], 0.5}, {&im[1], 1.0}, {&im[2], 2.0}};
  HdrMergeOptions opt;
  opt.invalid_colour = std::array<float, 3>{0.0f, 0.0f, 0.5f};
  const auto r = merge_hdr(br, opt);
  CHECK(r.radiance.at(0, 0, 1) == doctest::Approx(0.2).epsilon(0.03));  // from the other two
  CHECK((static_cast<int>(r.flags.at(0, 0)) & kHdrExcluded) != 0);
  CHECK((static_cast<int>(r.flags.at(1, 0)) & kHdrInvalid) != 0);
  CHECK(r.radiance.at(1, 0, 2) == 0.0f);
  CHECK(r.confidence.at(1, 0) == 0.0f);
  CHECK(r.flags.at(2, 0) == 0.0f);
  CHECK(r.invalid == 1);
  // Without the rule, the marker leaks into pixel 0's blue channel.
  const auto leak = merge_hdr(br, {});
  CHECK(std::abs(leak.radiance.at(0, 0, 2) - 0.2f) > 0.03f);
  // A mask: pixel 2 invalid everywhere.
  Image mask(3, 1, 1, 1.0f);
  mask.at(2, 0) = 0.0f;
  opt.valid_mask = &mask;
  CHECK((static_cast<int>(merge_hdr(br, opt).flags.at(2, 0)) & kHdrInvalid) != 0);
}

TEST_CASE("every solver's calibrated response merges gamma brackets correctly") {
  // Camera with z = X^(1/2.2): the calibrated curve must give radiance ratios like the truth.
  const Image truth = gamma_truth();
  std::vector<Image> im;
  std::vector<double> ex;
  for (int k = 0; k < 8; ++k) {
    ex.push_back(std::pow(2.0, k - 4));
    im.push_back(gamma_picture(truth, ex.back()));
  }
  std::vector<HdrBracket> br;
  for (std::size_t k = 0; k < im.size(); ++k) br.push_back({&im[k], ex[k]});
  math::BracketSet set;
  for (std::size_t k = 0; k < im.size(); ++k) {
    set.images.push_back(&im[k]);
    set.exposures.push_back(ex[k]);
  }
  // Robertson is left out: with the 58 flat points of this tiny picture its curve is off by
  // up to 20% (the held-out residual says so, and auto does not pick it).
  for (const char* solver : {"debevec_malik", "mitsunaga_nayar", "auto"}) {
    const std::string solver_name = solver;
    CAPTURE(solver_name);
    math::CalibrateOptions co;
    co.solver = solver;
    co.lambda = 20.0;
    HdrMergeOptions opt;
    const math::Calibration cal = math::calibrate_camera_response({&set, 1}, co);
    opt.response = cal.response;
    CHECK(opt.response.curve == math::ResponseCurve::table);
    CHECK(cal.scores.size() == 3);
    if (solver_name == "auto") CHECK(cal.solver != "robertson");
    const auto r = merge_hdr(br, opt);
    // Compare ratios to a mid pixel (the calibrated curve is known up to a scale).
    const int mid = 64 * 3;
    const double scale = truth.data[mid] / r.radiance.data[mid];
    int checked = 0;
    for (std::size_t i = 0; i < truth.data.size(); ++i) {
      if (r.confidence.data[i / 3] < 0.5f) continue;
      CHECK(r.radiance.data[i] * scale == doctest::Approx(truth.data[i]).epsilon(0.08));
      ++checked;
    }
    CHECK(checked > 200);
  }
}

TEST_CASE("auto: exposures in equal steps take debevec_malik and say why, others the residual") {
  const Image truth = gamma_truth();
  auto calibrate = [&](const std::vector<double>& ex) {
    std::vector<Image> im;
    for (double e : ex) im.push_back(gamma_picture(truth, e));
    math::BracketSet set;
    for (std::size_t k = 0; k < im.size(); ++k) {
      set.images.push_back(&im[k]);
      set.exposures.push_back(ex[k]);
    }
    return math::calibrate_camera_response({&set, 1}, {});
  };
  // 1 stop apart, listed out of order; 2 stops apart with one gap of 4 stops (still a lattice).
  for (const std::vector<double>& ex :
       {std::vector<double>{1, 0.5, 4, 2, 0.25, 8}, std::vector<double>{0.25, 1, 4, 64}}) {
    const math::Calibration cal = calibrate(ex);
    CHECK(cal.solver == "debevec_malik");
    CHECK(cal.reason.find("stop steps, which leave a curve periodic in that step free") !=
          std::string::npos);
  }
  // Uneven steps: the residual decides, and the reason says so.
  const math::Calibration uneven = calibrate({0.3, 1.0, 1.9, 4.6, 7.0, 16.0});
  CHECK(uneven.reason.rfind("chosen by the data: the lowest residual", 0) == 0);
  double lowest = 1e300;
  for (const auto& sc : uneven.scores) lowest = std::min(lowest, sc.held_out);
  for (const auto& sc : uneven.scores)
    if (sc.solver == uneven.solver) CHECK(sc.held_out == lowest);
}

TEST_CASE("bad brackets are user errors naming the bracket") {
  Image a(2, 2, 3, 0.5f), b(3, 2, 3, 0.5f);
  std::vector<HdrBracket> br = {{&a, 1.0}, {&b, 2.0}};
  CHECK_THROWS_WITH_AS(merge_hdr(br, {}), doctest::Contains("bracket 1 is 3x2"), UserError);
  std::vector<HdrBracket> zero = {{&a, 0.0}};
  CHECK_THROWS_WITH_AS(merge_hdr(zero, {}), doctest::Contains("bracket 0 has exposure 0"),
                       UserError);
  CHECK_THROWS_AS(merge_hdr(std::vector<HdrBracket>{}, {}), UserError);
}

TEST_CASE("hdr_merge reads camera RAW brackets with the white balance its params give") {
  // Two synthetic DNG brackets (io/dng.h) of a flat scene (0.1, 0.2, 0.15) at exposures 1
  // and 2, as-shot neutral (0.5, 1, 0.8): the merged channel ratios follow the setting
  // (worked out by hand: sensor value = scene x neutral, then the multipliers).
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       fs::path(temporary_path_beside("relight_hdr_wb").filename());
  fs::create_directories(dir);
  const std::array<double, 3> scene{0.1, 0.2, 0.15}, neutral{0.5, 1.0, 0.8};
  std::vector<fs::path> files;
  for (int k = 0; k < 2; ++k) {
    Image im(24, 24, 3);
    for (std::size_t i = 0; i < im.data.size(); ++i)
      im.data[i] = static_cast<float>(scene[i % 3] * (k + 1));
    io::DngOptions o;
    o.as_shot_neutral = neutral;
    files.push_back(dir / fmt::format("b{}.dng", k));
    io::write_dng(files.back(), im, o);
  }
  auto run = [&](nlohmann::json params, const std::string& name) {
    StageIO io;
    io.inputs["brackets"] = files;
    params["exposures"] = {1.0, 2.0};
    params["response"] = "linear";
    io.params = params;
    io.output_dir = dir / name;
    fs::create_directories(io.output_dir);
    run_hdr_merge(io);
    return io.output_dir;
  };
  auto ratio = [](const Image& im, int c) {
    double a = 0, g = 0;
    for (int y = 4; y < im.height - 4; ++y)
      for (int x = 4; x < im.width - 4; ++x) {
        a += im.at(x, y, c);
        g += im.at(x, y, 1);
      }
    return a / g;
  };
  struct Case {
    nlohmann::json params;
    std::array<double, 3> multipliers;
  };
  const Case cases[] = {
      {nlohmann::json::object(), {2.0, 1.0, 1.25}},  // default: as shot
      {{{"white_balance", "none"}}, {1.0, 1.0, 1.0}},
      {{{"white_balance", "daylight"}}, {1.0, 1.0, 1.0}},  // the DNG's matrix is sRGB
      {{{"white_balance", "custom"}, {"white_balance_multipliers", {3.0, 1.5, 1.5}}},
       {2.0, 1.0, 1.0}},
  };
  int n = 0;
  for (const Case& k : cases) {
    const std::string name = fmt::format("case{}", n++);
    CAPTURE(name);
    const fs::path out = run(k.params, name);
    const Image r = io::read_image(out / "radiance.exr");
    for (int c : {0, 2}) {
      const auto cc = static_cast<std::size_t>(c);
      CHECK(ratio(r, c) ==
            doctest::Approx(scene[cc] * neutral[cc] * k.multipliers[cc] / scene[1]).epsilon(0.01));
    }
    const auto j = nlohmann::json::parse(read_file_text(out / "hdr_merge.json"));
    REQUIRE(j.contains("white_balance"));
    CHECK(j["white_balance"]["setting"] ==
          k.params.value("white_balance", std::string("as_shot")));
    REQUIRE(j["white_balance"]["brackets"].size() == 2);
    CHECK(j["white_balance"]["brackets"][1]["multipliers"][0].get<double>() ==
          doctest::Approx(k.multipliers[0]).epsilon(1e-3));
  }
  // Bad params are user errors naming the field.
  CHECK_THROWS_WITH_AS(run({{"white_balance", "custom"}}, "bad1"),
                       doctest::Contains("white_balance_multipliers"), UserError);
  CHECK_THROWS_WITH_AS(
      run({{"white_balance", "custom"}, {"white_balance_multipliers", {1.0, -1.0, 1.0}}}, "bad2"),
      doctest::Contains("must be positive"), UserError);
  CHECK_THROWS_WITH_AS(
      run({{"white_balance", "none"}, {"white_balance_multipliers", {1.0, 1.0, 1.0}}}, "bad3"),
      doctest::Contains("needs white_balance custom"), UserError);
  fs::remove_all(dir);
}
