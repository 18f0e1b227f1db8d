#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "base/files.h"
#include "io/image_io.h"
#include "manifest/capture.h"
#include "math/probe.h"
#include "math/sphere.h"
#include "synth/camera.h"
#include "synth/captures.h"
#include "synth/raster.h"
#include "synth/shading.h"

using namespace relight;
using namespace relight::synth;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("relight_synth_test_" + name);
  fs::remove_all(p);
  return p;
}

Scene tiny_scene(int size) {
  Scene s = default_scene();
  s.width = s.height = size;
  return s;
}

// Every regular file under `dir`, relative, with its bytes.
std::map<std::string, std::vector<std::uint8_t>> files_of(const fs::path& dir) {
  std::map<std::string, std::vector<std::uint8_t>> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_file_bytes(e.path());
  }
  return out;
}

CaptureOptions tiny_options() {
  CaptureOptions o;
  o.lights = 12;
  o.conditions = 10;
  o.probe_width = 32;
  o.ball_size = 32;
  return o;
}

}  // namespace

TEST_CASE("light_stage: manifest decodes, images decode to the directional rendering") {
  const fs::path dir = fresh_dir("ls");
  const Scene scene = tiny_scene(40);
  const CaptureSummary sum = write_capture(CaptureKind::light_stage, scene, tiny_options(), dir);
  const manifest::CaptureManifest m = manifest::load_capture(sum.manifest);
  REQUIRE(m.light_stage.has_value());
  CHECK(m.light_stage->images.size() == 12);
  CHECK(m.ground_truth.has_value());
  CHECK(read_file_text(dir / "capture.yaml").rfind("# yaml-language-server: $schema=", 0) == 0);
  // The directions file points from the light toward the object: the negation of ours.
  std::istringstream in(read_file_text(dir / "light_directions.txt"));
  int n = 0;
  in >> n;
  CHECK(n == 12);
  const auto dirs = light_stage_directions(12, scene.seed);
  int upper = 0;
  for (int i = 0; i < 12; ++i) {
    double x, y, z;
    in >> x >> y >> z;
    CHECK(x == doctest::Approx(-dirs[static_cast<std::size_t>(i)].x).epsilon(1e-6));
    CHECK(y == doctest::Approx(-dirs[static_cast<std::size_t>(i)].y).epsilon(1e-6));
    upper += dirs[static_cast<std::size_t>(i)].y > 0 ? 1 : 0;
  }
  CHECK(upper == 8);  // two thirds above the horizon
  // Decode image 0 with gamma 2.2 and compare with the analytic rendering (up to the global
  // scale recorded in truth/light_stage.json): the ratio is constant where not clipped.
  std::istringstream li(read_file_text(dir / "light_intensities.txt"));
  double r, g, b;
  li >> r >> g >> b;
  CHECK(r == doctest::Approx(1.0).epsilon(0.15));
  const Image png = io::read_image(dir / "images" / "light_0.png");
  const SurfaceBuffer surf = cast_scene(scene);
  const Image ref = shade_directional(surf, dirs[0], {r, g, b}, scene.background);
  double lo = 1e30, hi = 0;
  for (std::size_t q = 0; q < ref.data.size(); ++q) {
    const double code = png.data[q];
    if (code < 0.2 || code > 0.95) continue;
    const double ratio = std::pow(code, 2.2) / ref.data[q];
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
  }
  REQUIRE(hi > 0);
  CHECK(hi / lo < 1.06);  // 8-bit quantisation only
  const Image mask = io::read_image(dir / "masks" / "object.png");
  CHECK(mask.channels == 1);
}

TEST_CASE("office_room: nine conditions, Program-mode shutters, brackets +-2 stops") {
  const fs::path dir = fresh_dir("office");
  const Scene scene = tiny_scene(48);
  const CaptureSummary sum = write_capture(CaptureKind::office_room, scene, tiny_options(), dir);
  const manifest::CaptureManifest m = manifest::load_capture(sum.manifest);
  REQUIRE(m.conditions.size() == 9);
  CHECK(m.reference() != nullptr);
  CHECK(m.reference()->id.value == "right_window_full");
  CHECK(m.dark_room() != nullptr);
  REQUIRE(m.colour_patches.size() == 1);
  CHECK(m.mask_sets.size() == 2);
  std::set<double> middles;
  for (const auto& c : m.conditions) {
    REQUIRE(c.brackets.size() == 3);
    const double t0 = c.brackets[0].shutter->value, t1 = c.brackets[1].shutter->value,
                 t2 = c.brackets[2].shutter->value;
    // AEB -2/0/+2 stops: ratios of nominal values within the camera's rounding.
    CHECK(std::log2(t1 / t0) == doctest::Approx(2.0).epsilon(0.06));
    CHECK(std::log2(t2 / t1) == doctest::Approx(2.0).epsilon(0.06));
    middles.insert(t1);
  }
  CHECK(middles.size() >= 4);  // Program mode changed the shutter between conditions
  // The dark room needs the longest exposure.
  CHECK(m.dark_room()->brackets[1].shutter->value >= *middles.rbegin());
  // The wall patch is a white Lambertian card: equal channels for an untinted light, orange
  // for the house lights.
  const Image rad = io::read_image(dir / "truth" / "radiance" / "house_front.exr");
  const auto& rect = m.colour_patches[0].rect.value;
  const float* px = rad.pixel(rect.x, rect.y);
  CHECK(px[0] > 1.5f * px[2]);
  const Image rw = io::read_image(dir / "truth" / "radiance" / "right_window_full.exr");
  CHECK(rw.pixel(rect.x, rect.y)[0] == doctest::Approx(rw.pixel(rect.x, rect.y)[2]).epsilon(0.1));
  // Brackets against the noise-free radiance: code^-1 / (t L) is 1 where not clipped.
  const auto& ref = *m.reference();
  double worst = 0;
  int used = 0;
  for (const auto& b : ref.brackets) {
    const Image ldr = io::read_image(b.image.value);
    for (std::size_t q = 0; q < ldr.data.size(); ++q) {
      const double s = linear_from_code(ldr.data[q], Encoding::srgb);
      const double want = rw.data[q] * b.shutter->value;
      if (want < 0.05 || want > 0.85) continue;
      worst = std::max(worst, std::abs(s / want - 1.0));
      ++used;
    }
  }
  CHECK(used > 100);
  CHECK(worst < 0.12);  // noise and 8-bit steps
}

TEST_CASE("office_room: the mirror ball unwraps back to the probe away from the rim") {
  const OfficeCondition dark = office_conditions()[4];
  REQUIRE(dark.id == "dark_room");
  const Image probe = office_probe(dark, 128);
  const Image ball = math::ball_from_latlong(probe, 256);
  const Image back = math::latlong_from_ball(ball, math::centred_circle(256, 256), 128);
  int checked = 0;
  for (int j = 0; j < 64; ++j) {
    for (int i = 0; i < 128; ++i) {
      const math::Vec3 d = math::latlong_pixel_direction(i, j, 128, 64);
      if (d.z < -0.5) continue;  // the rim: directions behind the ball are compressed
      for (int c = 0; c < 3; ++c) {
        REQUIRE(back.at(i, j, c) == doctest::Approx(probe.at(i, j, c)).epsilon(0.02));
      }
      ++checked;
    }
  }
  CHECK(checked > 4000);
}

TEST_CASE("free_form: lights avoid the blocked directions, ball in frame, truth directions") {
  const fs::path dir = fresh_dir("ff");
  const Scene scene = tiny_scene(64);
  const CaptureSummary sum = write_capture(CaptureKind::free_form, scene, tiny_options(), dir);
  const manifest::CaptureManifest m = manifest::load_capture(sum.manifest);
  REQUIRE(m.conditions.size() == 10);
  const auto dirs = free_form_directions(142, scene.seed);
  CHECK(dirs.size() == 142);
  for (const auto& d : dirs) {
    CHECK_FALSE(free_form_blocked(d));
    CHECK(d.y > -0.2);
  }
  std::istringstream in(read_file_text(dir / "truth" / "directions.txt"));
  int lines = 0;
  double x, y, z;
  while (in >> x >> y >> z) {
    CHECK(x * x + y * y + z * z == doctest::Approx(1.0).epsilon(1e-6));
    ++lines;
  }
  CHECK(lines == 10);
  // The ball shows the light: its brightest pixel is bright.
  const auto& c0 = m.conditions[0];
  REQUIRE(c0.probe.has_value());
  const auto circle = c0.probe->circle->value;
  const Image img = io::read_image(c0.brackets[0].image.value);
  float peak = 0;
  for (int yy = static_cast<int>(circle.cy - circle.r); yy < circle.cy + circle.r; ++yy)
    for (int xx = static_cast<int>(circle.cx - circle.r); xx < circle.cx + circle.r; ++xx)
      peak = std::max(peak, img.at(xx, yy, 1));
  CHECK(peak > 0.9f);
}

TEST_CASE("captures are byte-identical for the same seed and differ for another") {
  for (CaptureKind kind :
       {CaptureKind::light_stage, CaptureKind::office_room, CaptureKind::free_form}) {
    const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b"), c = fresh_dir("det_c");
    Scene s = tiny_scene(48);
    write_capture(kind, s, tiny_options(), a);
    write_capture(kind, s, tiny_options(), b);
    s.seed += 1;
    write_capture(kind, s, tiny_options(), c);
    const auto fa = files_of(a), fb = files_of(b), fc = files_of(c);
    CHECK(fa.size() == fb.size());
    CHECK(fa == fb);
    CHECK(fa != fc);
    fs::remove_all(a);
    fs::remove_all(b);
    fs::remove_all(c);
  }
}
