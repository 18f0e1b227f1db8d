// Free-form light stage: the mirror-ball highlight detector (stages/highlight_direction) and
// the directions it gathers (stages/collect_directions), on balls rendered here with a wide
// specular lobe, a second (table) reflection and an exposure set for the object, so the lobe
// saturates: the situation of thesis 6.1.2.
#include "stages/highlight_direction.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/probe.h"
#include "math/sphere.h"
#include "stages/light_directions.h"

using namespace relight;
using math::Vec3;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = math::kPi / 180.0;

double angle_deg(Vec3 a, Vec3 b) {
  return std::acos(std::clamp(math::dot(math::normalize(a), math::normalize(b)), -1.0, 1.0)) / kDeg;
}

double lobe(Vec3 r, Vec3 axis, double sigma) {
  const double a = std::acos(std::clamp(math::dot(r, axis), -1.0, 1.0));
  return std::exp(-0.5 * a * a / (sigma * sigma));
}

/// A W x W image with the ball filling a centred circle of radius r_px: a glossy lobe of
/// width `sigma` around `light` whose peak is `overexposure` times full scale (so it clips),
/// plus a table reflection at (x, -y, z) of `table` times the peak and a third of the width,
/// 8x8 supersampled, clipped to [0, 1] and quantised to 8 bits (an LDR picture, linear).
Image glare_ball(int w, double r_px, Vec3 light, double sigma = 12.0 * kDeg,
                 double overexposure = 6.0, double table_share = 0.35,
                 double table_width = 1.0 / 3.0) {
  Image im(w, w, 3, 0.0f);
  const math::Circle c{w / 2.0, w / 2.0, r_px};
  const Vec3 table{light.x, -light.y, light.z};
  constexpr int s = 8;
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      double acc = 0.0;
      for (int b = 0; b < s; ++b)
        for (int a = 0; a < s; ++a) {
          const math::DiskPoint p =
              math::disk_from_image_coord(c, x + (a + 0.5) / s, y + (b + 0.5) / s);
          if (p.a * p.a + p.b * p.b > 1.0) continue;
          const Vec3 r = math::ball_direction(p);
          acc += overexposure *
                     (lobe(r, light, sigma) + table_share * lobe(r, table, sigma * table_width)) +
                 0.02;  // dim room light everywhere
        }
      const double v = std::round(std::clamp(acc / (s * s), 0.0, 1.0) * 255.0) / 255.0;
      for (int ch = 0; ch < 3; ++ch) im.at(x, y, ch) = static_cast<float>(v);
    }
  return im;
}

/// The naive detector: the first brightest pixel in scan order, its centre's direction.
Vec3 brightest_pixel_direction(const Image& im, const math::Circle& c) {
  double best = -1;
  Vec3 d{0, 0, 1};
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const math::DiskPoint p = math::disk_from_image_coord(c, x + 0.5, y + 0.5);
      if (p.a * p.a + p.b * p.b > 1.0) continue;
      if (im.at(x, y, 1) > best) {
        best = im.at(x, y, 1);
        d = math::ball_direction(p);
      }
    }
  return d;
}

/// Light directions a hand-held light takes: above the table, not from behind the ball's rim.
std::vector<Vec3> test_lights() {
  std::vector<Vec3> out;
  for (double theta : {20.0, 45.0, 70.0, 90.0})
    for (double phi = -150.0; phi < 180.0; phi += 37.0) {
      const Vec3 d = math::direction_from_angles(theta * kDeg, phi * kDeg);
      if (d.z > -0.5) out.push_back(d);
    }
  return out;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("relight_ff_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST_CASE("highlight: within 2 degrees on a glare-y ball, where the brightest pixel is not") {
  const int w = 40;
  const double r = 16.0;  // the synth free-form ball at 96x72 pictures is 24 px across
  const math::Circle c{w / 2.0, w / 2.0, r};
  double sum = 0, worst = 0, naive_sum = 0;
  const auto lights = test_lights();
  REQUIRE(lights.size() >= 20);
  for (const Vec3& d : lights) {
    const Image im = glare_ball(w, r, d);
    const stages::Highlight h = stages::find_highlight(im, c);
    REQUIRE_MESSAGE(h.found, h.reason);
    const double e = angle_deg(h.direction, d);
    sum += e;
    worst = std::max(worst, e);
    naive_sum += angle_deg(brightest_pixel_direction(im, c), d);
    CHECK(h.confidence > 0.0);
    CHECK(h.confidence <= 1.0);
    CHECK(h.pixels > 4);  // the saturated blob is wide
  }
  const double mean = sum / lights.size(), naive = naive_sum / lights.size();
  MESSAGE("detector mean ", mean, " max ", worst, " deg; brightest pixel mean ", naive, " deg");
  CHECK(mean < 2.0);
  CHECK(worst < 5.0);
  // The test can fail: the brightest pixel of the clipped blob is far off.
  CHECK(naive > 3.0 * 2.0);
}

TEST_CASE("highlight: the table's secondary reflection does not win, confidence reflects it") {
  const int w = 40;
  const math::Circle c{w / 2.0, w / 2.0, 16.0};
  const Vec3 d = math::direction_from_angles(40 * kDeg, 30 * kDeg);
  // A glossy table: its saturated spot is a separate region, smaller than the ball's glare.
  const stages::Highlight h =
      stages::find_highlight(glare_ball(w, 16.0, d, 12.0 * kDeg, 6.0, 0.6, 0.5), c);
  REQUIRE(h.found);
  CHECK(angle_deg(h.direction, d) < 2.0);
  CHECK(h.components >= 2);  // the table spot is a separate region above the threshold
  CHECK(h.dominance < 1.0);
  CHECK(h.dominance > 0.5);
  // The ball point of the direction is where the light shows.
  const math::DiskPoint at = math::ball_point_from_direction(d);
  double x = 0, y = 0;
  math::image_coord_from_disk(c, at, x, y);
  CHECK(std::hypot(h.x - x, h.y - y) < 0.5);
}

TEST_CASE("highlight: a ball without a highlight is reported, not guessed") {
  const math::Circle c{20, 20, 16};
  Image flat(40, 40, 3, 0.3f);
  stages::Highlight h = stages::find_highlight(flat, c);
  CHECK_FALSE(h.found);
  CHECK(h.reason.find("median") != std::string::npos);
  Image black(40, 40, 3, 0.0f);
  h = stages::find_highlight(black, c);
  CHECK_FALSE(h.found);
  CHECK(h.reason == "the ball is black");

  // The stage fails naming the condition and the image, and says how to override.
  const fs::path dir = fresh_dir("none");
  io::write_image(dir / "flat.png", flat);
  stages::StageIO io;
  io.params = {{"condition", "light_007"}, {"circle", {20, 20, 16}}, {"response", "gamma"}};
  io.inputs["ball"] = {dir / "flat.png"};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  try {
    stages::run_highlight_direction(io);
    FAIL("expected a UserError");
  } catch (const UserError& e) {
    const std::string m = e.what();
    CHECK(m.find("condition 'light_007'") != std::string::npos);
    CHECK(m.find("flat.png") != std::string::npos);
    CHECK(m.find("no highlight found") != std::string::npos);
    CHECK(m.find("ball_pixel") != std::string::npos);
    CHECK(m.find("theta") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(io.output("light.json")));
}

TEST_CASE("highlight stage: detect, manual direction and manual ball pixel") {
  const fs::path dir = fresh_dir("modes");
  const Vec3 d = math::direction_from_angles(60 * kDeg, -40 * kDeg);
  const Image ball = glare_ball(40, 16.0, d);
  // An 8-bit picture with gamma 2.2, as a free-form capture stores it.
  Image encoded = ball;
  for (float& v : encoded.data) v = static_cast<float>(std::pow(v, 1.0 / 2.2));
  io::write_image(dir / "ball.png", encoded);
  auto run = [&](nlohmann::json params, bool with_image) {
    stages::StageIO io;
    io.params = std::move(params);
    if (with_image) io.inputs["ball"] = {dir / "ball.png"};
    io.output_dir = dir / "out";
    fs::remove_all(io.output_dir);
    fs::create_directories(io.output_dir);
    stages::run_highlight_direction(io);
    return nlohmann::json::parse(read_file_text(io.output("light.json")));
  };
  auto dir_of = [](const nlohmann::json& j) {
    return Vec3{j["direction"][0].get<double>(), j["direction"][1].get<double>(),
                j["direction"][2].get<double>()};
  };
  nlohmann::json j = run(
      {{"condition", "a"}, {"circle", {20, 20, 16}}, {"response", "gamma"}, {"gamma", 2.2}}, true);
  CHECK(j["source"] == "detected");
  CHECK(angle_deg(dir_of(j), d) < 2.0);
  CHECK(j["confidence"].get<double>() > 0.3);
  CHECK(j["theta_deg"].get<double>() == doctest::Approx(60).epsilon(0.05));

  // Manual direction: the picture is not even read.
  const Vec3 m = math::normalize(Vec3{-0.3, 0.2, 0.9});
  j = run({{"condition", "a"}, {"mode", "direction"}, {"direction", {-0.6, 0.4, 1.8}}}, false);
  CHECK(j["source"] == "manual direction");
  CHECK(angle_deg(dir_of(j), m) < 1e-9);
  CHECK(j["confidence"] == 1.0);

  // Manual ball pixel: the pixel centre's direction, and the pixel echoed back.
  j = run({{"condition", "a"},
           {"mode", "ball_pixel"},
           {"circle", {20, 20, 16}},
           {"ball_pixel", {25, 12}}},
          false);
  CHECK(j["source"] == "manual ball pixel");
  CHECK(angle_deg(dir_of(j), stages::direction_from_ball_pixel({20, 20, 16}, 25, 12)) < 1e-9);
  CHECK(j["ball_pixel"][0].get<double>() == doctest::Approx(25));
  CHECK(j["ball_pixel"][1].get<double>() == doctest::Approx(12));
  CHECK_THROWS_WITH_AS(run({{"condition", "a"},
                            {"mode", "ball_pixel"},
                            {"circle", {20, 20, 16}},
                            {"ball_pixel", {1, 1}}},
                           false),
                       doctest::Contains("lies outside the ball's circle"), UserError);
}

TEST_CASE("direction_from_ball_pixel: integer pixels are centres, round trip with the ball") {
  const math::Circle c{32, 32, 20};
  // The centre pixel (31.5 + 0.5 = 32) shows the camera direction +z.
  CHECK(angle_deg(stages::direction_from_ball_pixel(c, 31.5, 31.5), {0, 0, 1}) < 1e-9);
  for (const Vec3& d : test_lights()) {
    double x = 0, y = 0;
    math::image_coord_from_disk(c, math::ball_point_from_direction(d), x, y);
    CHECK(angle_deg(stages::direction_from_ball_pixel(c, x - 0.5, y - 0.5), d) < 1e-6);
  }
}

namespace {

/// Light at angle 2 alpha from the camera (+z), its highlight at alpha from the view axis on
/// the ball, toward azimuth psi around the view axis.
Vec3 light_at(double alpha_deg, double psi_deg) {
  const double g = 2.0 * alpha_deg * kDeg, p = psi_deg * kDeg;
  return {std::sin(g) * std::cos(p), std::sin(g) * std::sin(p), std::cos(g)};
}

struct BinStats {
  double sum = 0, worst = 0, conf = 0, conf_max = 0;
  int n = 0;
};

}  // namespace

TEST_CASE("highlight: error by distance from the view axis, rim pixels and honest confidence") {
  // Bins of alpha, the highlight's angle from the view axis on the ball (the light is 2 alpha
  // from the camera): 0-30, 30-60, 60-80, 80-90 degrees. Old = pixel centres inside the disk
  // only (rim_pixels off). Measured (mean deg, r = 12 / 16 px): old 1.1 0.9 3.8 20.1 / 0.9
  // 0.8 2.2 14.1; new 1.1 0.9 2.5 16.9 / 0.9 0.8 2.0 10.4. Mean confidence per bin, new
  // (r = 12): 0.73 0.61 0.29 0.09; the old rim factor (cos alpha / 0.3) gave 0.91 0.91 0.87
  // 0.36, i.e. 10 degrees off at 0.87.
  for (double r_px : {12.0, 16.0}) {
    const int w = static_cast<int>(2 * r_px) + 4;
    const math::Circle c{w / 2.0, w / 2.0, r_px};
    BinStats st[2][4];
    for (double alpha = 3.0; alpha < 90.0; alpha += 4.0) {
      const int bin = alpha < 30 ? 0 : alpha < 60 ? 1 : alpha < 80 ? 2 : 3;
      for (double psi = 7.0; psi < 360.0; psi += 45.0) {
        const Vec3 d = light_at(alpha, psi);
        const Image im = glare_ball(w, r_px, d);
        for (int m = 0; m < 2; ++m) {
          stages::HighlightOptions o;
          o.rim_pixels = m == 1;
          const stages::Highlight h = stages::find_highlight(im, c, o);
          REQUIRE(h.found);
          const double e = angle_deg(h.direction, d);
          BinStats& b = st[m][bin];
          b.sum += e;
          b.worst = std::max(b.worst, e);
          b.conf += h.confidence;
          ++b.n;
          if (m == 1) {
            // Honest: a direction more than 8 degrees off never claims confidence 0.5.
            const bool honest = e < 8.0 || h.confidence < 0.5;
            CHECK_MESSAGE(honest, "alpha ", alpha, " psi ", psi, " error ", e, " confidence ",
                          h.confidence);
            b.conf_max = std::max(b.conf_max, h.confidence);
          }
        }
      }
    }
    double mean[2][4], conf[2][4];
    for (int m = 0; m < 2; ++m)
      for (int b = 0; b < 4; ++b) {
        mean[m][b] = st[m][b].sum / st[m][b].n;
        conf[m][b] = st[m][b].conf / st[m][b].n;
        MESSAGE("r ", r_px, m ? " new" : " old", " bin ", b, ": n ", st[m][b].n, " mean ",
                mean[m][b], " max ", st[m][b].worst, " mean confidence ", conf[m][b]);
      }
    // Away from the rim: within 2 degrees on average (a pixel is 7-14 degrees there).
    CHECK(mean[1][0] < 2.0);
    CHECK(mean[1][1] < 2.0);
    // Near the rim: better than without the rim's partial pixels.
    CHECK(mean[1][2] < mean[0][2]);
    CHECK(mean[1][3] < 0.9 * mean[0][3]);
    CHECK(mean[1][2] < (r_px < 14 ? 3.5 : 2.5));
    // The confidence follows the error: high in the middle, low at the rim.
    CHECK(conf[1][0] > 0.6);
    CHECK(conf[1][1] > 0.5);
    CHECK(conf[1][3] < 0.15);
    CHECK(st[1][3].conf_max < 0.25);
    CHECK(conf[1][2] < conf[1][1]);
  }
}

TEST_CASE("highlight stage: on_uncertain fail names the picture, skip records it") {
  const fs::path dir = fresh_dir("uncertain");
  // Two equal lobes (a second lamp, or the table as bright as the light): dominance 0.5, and
  // a flat ball with no highlight at all.
  const Vec3 d1 = math::direction_from_angles(50 * kDeg, -60 * kDeg);
  const Vec3 d2 = math::direction_from_angles(50 * kDeg, 60 * kDeg);
  Image two = glare_ball(40, 16.0, d1, 10 * kDeg, 6.0, 0.0);
  const Image other = glare_ball(40, 16.0, d2, 10 * kDeg, 6.0, 0.0);
  for (std::size_t i = 0; i < two.data.size(); ++i) two.data[i] = std::max(two.data[i], other.data[i]);
  io::write_image(dir / "two_blobs.png", two);
  io::write_image(dir / "flat.png", Image(40, 40, 3, 0.3f));
  auto run = [&](const std::string& picture, const std::string& on_uncertain, double min_conf) {
    stages::StageIO io;
    io.params = {{"condition", "light_042"},    {"circle", {20, 20, 16}},
                 {"response", "linear"},        {"min_confidence", min_conf},
                 {"on_uncertain", on_uncertain}};
    io.inputs["ball"] = {dir / picture};
    io.output_dir = dir / "out";
    fs::remove_all(io.output_dir);
    fs::create_directories(io.output_dir);
    stages::run_highlight_direction(io);
    return nlohmann::json::parse(read_file_text(io.output("light.json")));
  };
  // Default (fail): the run stops naming the condition, the picture and the way out.
  for (const std::string picture : {"two_blobs.png", "flat.png"}) {
    try {
      run(picture, "fail", 0.6);
      FAIL("expected a UserError for " << picture);
    } catch (const UserError& e) {
      const std::string m = e.what();
      CHECK(m.find("condition 'light_042'") != std::string::npos);
      CHECK(m.find(picture) != std::string::npos);
      CHECK(m.find("on_uncertain: skip") != std::string::npos);
    }
  }
  // The same pictures pass the default threshold when certain enough: the two blobs do at 0.01.
  CHECK_FALSE(run("two_blobs.png", "fail", 0.01).contains("skipped"));
  // skip: light.json says so, with the reason; the direction is the detector's best guess.
  nlohmann::json j = run("two_blobs.png", "skip", 0.6);
  CHECK(j["skipped"] == true);
  CHECK(j["skip_reason"].get<std::string>().find("uncertain") != std::string::npos);
  CHECK(j["skip_reason"].get<std::string>().find("two_blobs.png") != std::string::npos);
  CHECK(j["detector"]["components"].get<int>() >= 2);
  j = run("flat.png", "skip", 0.01);
  CHECK(j["skipped"] == true);
  CHECK(j["skip_reason"].get<std::string>().find("no highlight found") != std::string::npos);
  CHECK(j["confidence"] == 0.0);
}
