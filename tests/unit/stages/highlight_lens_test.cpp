// The free-form light stage's field of view when the manifest gives none: the lens in the
// picture's EXIF block (FocalLengthIn35mmFilm, or FocalLength over the sensor width from
// FocalPlaneXResolution), else the orthographic default, each recorded in light.json. The
// ball is traced here through a pinhole camera (own sphere intersection, not BallView's) off
// the picture's centre, so the light is known exactly; the picture is an 8-bit PNG whose EXIF
// block the test writes with libexiv2.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>
#pragma GCC diagnostic pop

#include "base/files.h"
#include "io/image_io.h"
#include "math/sphere.h"
#include "stages/highlight_direction.h"

using namespace relight;
using math::Vec3;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = math::kPi / 180.0;

double angle_deg(Vec3 a, Vec3 b) {
  return std::acos(std::clamp(math::dot(math::normalize(a), math::normalize(b)), -1.0, 1.0)) / kDeg;
}

struct Scene {
  int w = 240, h = 160;  // 3:2, as a 36 x 24 mm frame
  double fov_deg = 0;
  Vec3 centre;  // ball centre, camera frame (camera at 0 looking along -z, y up)
  double radius = 1;
  Vec3 light;
  double f() const { return 0.5 * w / std::tan(0.5 * fov_deg * kDeg); }
  Vec3 ray(double x, double y) const {
    return math::normalize(Vec3{(x - w / 2.0) / f(), -(y - h / 2.0) / f(), -1});
  }
  bool hits(double x, double y) const {
    const Vec3 q = ray(x, y);
    const double b = math::dot(q, centre);
    return b * b - math::dot(centre, centre) + radius * radius >= 0;
  }
};

/// The traced picture: a glossy lobe (10 deg) about the light, clipped, 4x4 supersampled, plus a
/// dim room; gamma 2.2, 8 bits.
Image render(const Scene& s) {
  Image im(s.w, s.h, 3, 0.0f);
  constexpr int n = 4;
  for (int y = 0; y < s.h; ++y)
    for (int x = 0; x < s.w; ++x) {
      double acc = 0;
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          const Vec3 q = s.ray(x + (a + 0.5) / n, y + (b + 0.5) / n);
          const double bq = math::dot(q, s.centre);
          const double disc = bq * bq - math::dot(s.centre, s.centre) + s.radius * s.radius;
          if (disc < 0) {
            acc += 0.05;
            continue;
          }
          const Vec3 p = (bq - std::sqrt(disc)) * q;
          const Vec3 nn = (1.0 / s.radius) * (p - s.centre);
          const Vec3 r = q - 2 * math::dot(q, nn) * nn;
          const double ang = std::acos(std::clamp(math::dot(r, s.light), -1.0, 1.0));
          acc += 0.02 + 4.0 * std::exp(-0.5 * ang * ang / (10 * kDeg * 10 * kDeg));
        }
      const double v = std::pow(std::clamp(acc / (n * n), 0.0, 1.0), 1 / 2.2);
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = static_cast<float>(std::round(v * 255) / 255);
    }
  return im;
}

/// The circle a user or detector fits to the outline: centre the outline's centre (bisection
/// along rays from the projected sphere centre, then the mean of the outline points), r the
/// mean distance to the outline.
std::array<double, 3> outline_circle(const Scene& s) {
  const double pcx = s.w / 2.0 + s.f() * s.centre.x / -s.centre.z;
  const double pcy = s.h / 2.0 - s.f() * s.centre.y / -s.centre.z;
  auto edge = [&](double cx, double cy, double t) {
    double lo = 0, hi = s.w;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (lo + hi);
      (s.hits(cx + m * std::cos(t), cy + m * std::sin(t)) ? lo : hi) = m;
    }
    return lo;
  };
  const int k = 360;
  double mx = 0, my = 0;
  for (int i = 0; i < k; ++i) {
    const double t = 2 * math::kPi * i / k, d = edge(pcx, pcy, t);
    mx += (pcx + d * std::cos(t)) / k;
    my += (pcy + d * std::sin(t)) / k;
  }
  double r = 0;
  for (int i = 0; i < k; ++i) r += edge(mx, my, 2 * math::kPi * (i + 0.5) / k) / k;
  return {mx, my, r};
}

void write_lens_exif(const fs::path& p, double focal_mm, int focal_35mm, double px_per_mm) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  Exiv2::Image::AutoPtr im = Exiv2::ImageFactory::open(p.string());
  im->readMetadata();
  Exiv2::ExifData data;
  data["Exif.Photo.FocalLength"] = Exiv2::URational(static_cast<uint32_t>(focal_mm * 10), 10);
  if (focal_35mm > 0) data["Exif.Photo.FocalLengthIn35mmFilm"] = uint16_t(focal_35mm);
  if (px_per_mm > 0) {
    data["Exif.Photo.FocalPlaneXResolution"] =
        Exiv2::URational(static_cast<uint32_t>(px_per_mm * 1000), 1000);
    data["Exif.Photo.FocalPlaneResolutionUnit"] = uint16_t(4);  // mm
  }
  im->setExifData(data);
  im->writeMetadata();
#pragma GCC diagnostic pop
}

}  // namespace

TEST_CASE("highlight stage: the lens from EXIF (35 mm equivalent, focal + sensor) when the manifest has none") {
  const fs::path dir = fs::temp_directory_path() / "relight_ff_lens_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A 28 mm-equivalent lens: 2 atan(36 / 56) = 65.47 deg across the 3:2 picture; the ball in
  // the upper left, about 27 degrees off the view axis; a light 40 deg off that ball's axis.
  Scene s;
  s.fov_deg = 2 * std::atan(36.0 / (2 * 28.0)) / kDeg;
  s.centre = Vec3{-4.3, 2.5, -10.0};
  s.radius = 0.9;
  const Vec3 to_camera = math::normalize(-1.0 * s.centre);
  s.light = math::normalize(to_camera + Vec3{0.55, 0.6, 0.0});
  const std::array<double, 3> c = outline_circle(s);
  INFO("circle " << c[0] << " " << c[1] << " " << c[2]);
  REQUIRE(c[2] > 8);
  io::write_image(dir / "ball_35mm.png", render(s));
  io::write_image(dir / "ball_sensor.png", render(s));
  io::write_image(dir / "ball_none.png", render(s));
  write_lens_exif(dir / "ball_35mm.png", 18.7, 28, 0);
  // FocalLength 18.7 mm on a 240 px / 10 px per mm = 24 mm wide sensor: 65.3 deg.
  write_lens_exif(dir / "ball_sensor.png", 18.7, 0, 10.0);
  auto run = [&](const std::string& picture, nlohmann::json fov) {
    stages::StageIO io;
    io.params = {{"condition", "c"}, {"circle", {c[0], c[1], c[2]}}, {"response", "gamma"},
                 {"gamma", 2.2}};
    if (!fov.is_null()) io.params["fov_deg"] = fov;
    io.inputs["ball"] = {dir / picture};
    io.output_dir = dir / "out";
    fs::remove_all(io.output_dir);
    fs::create_directories(io.output_dir);
    stages::run_highlight_direction(io);
    return nlohmann::json::parse(read_file_text(io.output("light.json")));
  };
  auto err = [&](const nlohmann::json& j) {
    return angle_deg(Vec3{j["direction"][0].get<double>(), j["direction"][1].get<double>(),
                          j["direction"][2].get<double>()},
                     s.light);
  };
  const nlohmann::json m = run("ball_none.png", s.fov_deg);
  const nlohmann::json e35 = run("ball_35mm.png", nullptr);
  const nlohmann::json es = run("ball_sensor.png", nullptr);
  const nlohmann::json o = run("ball_none.png", nullptr);
  MESSAGE("error (deg): manifest fov " << err(m) << ", EXIF 35mm " << err(e35)
                                      << ", EXIF focal+sensor " << err(es) << ", orthographic "
                                      << err(o));
  CHECK(m["camera"]["fov_source"] == "manifest");
  CHECK(m["camera"]["guessed"] == false);
  CHECK(e35["camera"]["fov_source"] == "EXIF 35mm-equivalent");
  CHECK(e35["camera"]["guessed"] == true);
  CHECK(e35["camera"]["fov_deg"].get<double>() == doctest::Approx(s.fov_deg).epsilon(1e-6));
  CHECK(es["camera"]["fov_source"] == "EXIF focal + sensor");
  CHECK(es["camera"]["fov_deg"].get<double>() ==
        doctest::Approx(2 * std::atan(24.0 / (2 * 18.7)) / kDeg).epsilon(1e-4));
  CHECK(o["camera"]["fov_source"] == "orthographic default");
  CHECK(o["camera"]["fov_deg"].is_null());
  // The perspective model through the EXIF lens is the manifest's (the same 65.47 deg from the
  // 35 mm equivalent), within the 3 degrees (measured 2.3: a 10-degree lobe clipped in
  // 8 bits on an 18 px ball); the orthographic default is off by far more (measured 18.7).
  CHECK(err(e35) == doctest::Approx(err(m)).epsilon(1e-9));
  CHECK(err(m) < 3.0);
  CHECK(err(es) < 3.0);
  CHECK(err(o) > 10.0);
}
