// The probe stages' "find the ball" option (stages/ball_circle): probe_unwrap without a circle
// finds the ball in its picture and records it in ball.json; a picture without a convincing
// ball is a UserError listing the candidates and how to give the circle.
#include "stages/ball_circle.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/probe.h"
#include "stages/probe_unwrap.h"

using namespace relight;
namespace fs = std::filesystem;

namespace {

// A chrome ball (a sky/floor room with bright blocks and a lamp) at (cx, cy, r) on a dim
// background with a few rectangles, 4x4 supersampled, linear float.
Image chrome_scene(int w, int h, double cx, double cy, double r) {
  Image im(w, h, 3, 0.1f);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> X(0, w - 1), Y(0, h - 1), S(4, 30);
  for (int k = 0; k < 12; ++k) {
    const int x0 = X(rng), y0 = Y(rng), rw = S(rng), rh = S(rng);
    const float v = 0.05f + 0.02f * static_cast<float>(k);
    for (int y = y0; y < std::min(h, y0 + rh); ++y)
      for (int x = x0; x < std::min(w, x0 + rw); ++x)
        for (int c = 0; c < 3; ++c) im.at(x, y, c) = v;
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double acc[3] = {0, 0, 0};
      int n = 0;
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) {
          const math::DiskPoint p{(x + (a + 0.5) / 4 - cx) / r, (cy - y - (b + 0.5) / 4) / r};
          if (p.a * p.a + p.b * p.b > 1) continue;
          const math::Vec3 d = math::ball_direction(p);
          double v = d.y > 0 ? 0.5 + 0.4 * d.y : 0.3;
          if (std::sin(5 * std::atan2(d.x, d.z)) > 0.5 && d.y > -0.2) v *= 1.8;
          if (math::dot(d, math::normalize({0.3, 0.6, 0.7})) > 0.995) v = 20;
          for (double& c : acc) c += 0.7 * v;
          ++n;
        }
      for (int c = 0; c < 3; ++c)
        im.at(x, y, c) = static_cast<float>(acc[c] / 16 + im.at(x, y, c) * (16 - n) / 16.0);
    }
  return im;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("relight_ball_circle_" + name);
  fs::remove_all(d);
  fs::create_directories(d / "out");
  return d;
}

}  // namespace

TEST_CASE("probe_unwrap without a circle finds the ball and records it") {
  const fs::path dir = fresh("unwrap");
  io::write_image(dir / "ball.exr", chrome_scene(160, 120, 70.3, 62.6, 30));
  stages::StageIO io;
  io.params = {{"resolution", {32, 16}}};
  io.inputs["ball"] = {dir / "ball.exr"};
  io.output_dir = dir / "out";
  stages::run_probe_unwrap(io);
  const nlohmann::json j = nlohmann::json::parse(read_file_text(io.output("ball.json")));
  CHECK(j["source"] == "found");
  CHECK(std::hypot(j["circle"][0].get<double>() - 70.3, j["circle"][1].get<double>() - 62.6) < 1.0);
  CHECK(std::abs(j["circle"][2].get<double>() - 30) < 0.5);
  CHECK(j["confidence"].get<double>() >= 0.2);
  CHECK(fs::exists(io.output("latlong.exr")));

  // Given a circle, it is used as is and said so.
  io.params = {{"resolution", {32, 16}}, {"circle", {70, 62, 30}}};
  stages::run_probe_unwrap(io);
  const nlohmann::json g = nlohmann::json::parse(read_file_text(io.output("ball.json")));
  CHECK(g["source"] == "manifest");
  CHECK(g["circle"] == nlohmann::json({70, 62, 30}));
}

TEST_CASE("no convincing ball: the error lists candidates and the manual circle") {
  Image flat(64, 48, 3, 0.2f);
  for (int y = 10; y < 30; ++y)
    for (int x = 10; x < 40; ++x)
      for (int c = 0; c < 3; ++c) flat.at(x, y, c) = 0.6f;
  try {
    stages::choose_ball_circle(nlohmann::json(), flat, "probe_unwrap", "wall.png");
    FAIL("expected a UserError");
  } catch (const UserError& e) {
    const std::string m = e.what();
    CHECK(m.find("no convincing mirror ball found in wall.png") != std::string::npos);
    CHECK(m.find("circle: [cx, cy, r]") != std::string::npos);
  }
  CHECK_THROWS_AS(stages::choose_ball_circle(nlohmann::json::array({1, 2}), flat, "x", "y"), UserError);
}
