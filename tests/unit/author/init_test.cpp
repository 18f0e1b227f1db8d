// `relight-pipeline init` (src/author): folders of pictures this test writes itself (JPEGs with
// EXIF blocks from libexiv2, PNGs without, HDR ball pictures, a light stage) grouped into
// conditions and brackets, written as a manifest, and that manifest checked by the real
// manifest reader: TODOs are errors at their lines, found values validate.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>
#pragma GCC diagnostic pop

#include "author/capture_writer.h"
#include "author/group.h"
#include "author/scan.h"
#include "base/files.h"
#include "io/image_io.h"
#include "manifest/capture.h"
#include "math/probe.h"

namespace fs = std::filesystem;
using namespace relight;
using namespace relight::author;

namespace {

fs::path work_dir(const char* name) {
  const fs::path d =
      fs::temp_directory_path() / fs::path(temporary_path_beside(name).filename());
  fs::create_directories(d);
  return d;
}

/// A grey JPEG with an EXIF exposure time 1/den s, f/8, ISO 200, taken at 10:mm:ss.
void jpeg(const fs::path& p, int grey, std::uint32_t den, int seconds_after_ten) {
  REQUIRE(cv::imwrite(p.string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar(grey, grey, grey))));
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  Exiv2::Image::AutoPtr im = Exiv2::ImageFactory::open(p.string());
  im->readMetadata();
  Exiv2::ExifData data;
  data["Exif.Photo.ExposureTime"] = Exiv2::URational(1, den);
  data["Exif.Photo.FNumber"] = Exiv2::URational(80, 10);
  data["Exif.Photo.ISOSpeedRatings"] = std::uint16_t(200);
  data["Exif.Photo.DateTimeOriginal"] =
      fmt::format("2026:03:04 10:{:02}:{:02}", seconds_after_ten / 60, seconds_after_ten % 60);
  im->setExifData(data);
  im->writeMetadata();
#pragma GCC diagnostic pop
}

/// A square HDR picture of a ball: bright inside the inscribed circle, black outside.
void ball_exr(const fs::path& p, int size) {
  Image im(size, size, 3, 0.0f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (std::hypot(x + 0.5 - 0.5 * size, y + 0.5 - 0.5 * size) < 0.5 * size - 0.5)
        for (int c = 0; c < 3; ++c) im.at(x, y, c) = 0.2f + 0.01f * static_cast<float>((x + y) % 7);
  io::write_image(p, im);
}

InitResult init(const fs::path& dir, CaptureKind kind, Grouping& g,
                std::vector<Picture>& pictures) {
  std::vector<std::string> warnings;
  pictures = scan_folder(dir, warnings);
  g = group_pictures(pictures, kind);
  InitOptions o;
  o.kind = kind;
  o.dir = dir;
  o.manifest = dir / "capture.yaml";
  InitResult r = write_init_manifest(g, o);
  write_file_atomic(o.manifest, r.yaml);
  return r;
}

/// The 1-based line of `text` holding `needle` (0 when none).
int line_of(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  int n = 0;
  for (std::string s; std::getline(in, s);) {
    ++n;
    if (s.find(needle) != std::string::npos) return n;
  }
  return 0;
}

}  // namespace

TEST_CASE("camera-numbered EXIF brackets group by exposure and time, the ball circle is a TODO") {
  const fs::path dir = work_dir("relight_init_seq");
  // Two conditions of three brackets (1/250, 1/60, 1/15), a minute apart, one numbering.
  const std::uint32_t dens[] = {250, 60, 15};
  for (int k = 0; k < 6; ++k)
    jpeg(dir / fmt::format("IMG_{:04}.jpg", k + 1), 40 + 30 * (k % 3), dens[k % 3],
         (k / 3) * 60 + (k % 3));
  Grouping g;
  std::vector<Picture> pictures;
  const InitResult r = init(dir, CaptureKind::office_room, g, pictures);
  REQUIRE(g.conditions.size() == 2);
  for (const auto& c : g.conditions) {
    REQUIRE(c.brackets.size() == 3);
    CHECK(c.grouped_by.find("capture time and exposure") != std::string::npos);
  }
  CHECK(g.conditions[1].brackets[0]->name == "IMG_0004.jpg");
  CHECK(g.conditions[1].id == "IMG_2");
  CHECK(r.yaml.find("shutter: '1/60'}  # found: EXIF exposure time") != std::string::npos);
  CHECK(r.yaml.find("aperture: f/8  # found: EXIF") != std::string::npos);
  CHECK(r.yaml.find("iso: 200") != std::string::npos);
  CHECK(r.todos == 2);  // no ball to be found in grey pictures: one circle per condition
  const std::string table = decision_table(r.decisions);
  CHECK(table.find("IMG_0005.jpg") != std::string::npos);

  // validate: each TODO is an error at its own line, with init's comment.
  manifest::Problems problems;
  CHECK_FALSE(manifest::check_capture(dir / "capture.yaml", problems));
  REQUIRE(problems.items.size() == 2);
  const int line = line_of(r.yaml, "circle: TODO");
  REQUIRE(line > 0);
  CHECK(problems.items[0].loc.line == line);
  CHECK(problems.items[0].message.find("still TODO") != std::string::npos);
  CHECK(problems.items[0].message.find("mirror ball's circle") != std::string::npos);

  // Filled in, the manifest validates as written.
  std::string filled = r.yaml;
  for (std::size_t at; (at = filled.find("circle: TODO")) != std::string::npos;)
    filled.replace(at, 12, "circle: [16, 12, 8]");
  write_file_atomic(dir / "capture.yaml", filled);
  manifest::Problems again;
  const auto m = manifest::check_capture(dir / "capture.yaml", again);
  REQUIRE_MESSAGE(m, again.str());
  CHECK(m->conditions.size() == 2);
  CHECK(m->conditions[0].role.value == manifest::Role::reference);
  REQUIRE(m->conditions[0].brackets[2].shutter);
  CHECK(m->conditions[0].brackets[2].shutter->value == doctest::Approx(1.0 / 15));
  fs::remove_all(dir);
}

TEST_CASE("name-grouped conditions with their ball pictures validate without edits") {
  const fs::path dir = work_dir("relight_init_names");
  const char* names[] = {"lamp", "window"};
  for (int c = 0; c < 2; ++c) {
    jpeg(dir / fmt::format("{}_0.jpg", names[c]), 60, 125, 100 * c);
    jpeg(dir / fmt::format("{}_1.jpg", names[c]), 120, 30, 100 * c + 2);
    ball_exr(dir / fmt::format("{}_ball.exr", names[c]), 20);
  }
  Grouping g;
  std::vector<Picture> pictures;
  const InitResult r = init(dir, CaptureKind::office_room, g, pictures);
  REQUIRE(g.conditions.size() == 2);
  CHECK(g.conditions[0].id == "lamp");
  REQUIRE(g.conditions[0].probe.size() == 1);
  CHECK(g.conditions[0].probe[0]->name == "lamp_ball.exr");
  CHECK(r.todos == 0);
  CHECK(r.yaml.find("circle: [10, 10, 10]}  # found: ball at (10, 10) r 10, confidence 1.00") !=
        std::string::npos);
  manifest::Problems problems;
  const auto m = manifest::check_capture(dir / "capture.yaml", problems);
  REQUIRE_MESSAGE(m, problems.str());
  REQUIRE(m->conditions[1].probe);
  REQUIRE(m->conditions[1].probe->circle);
  CHECK(m->conditions[1].probe->circle->value.r == doctest::Approx(10));
  fs::remove_all(dir);
}

TEST_CASE("pictures without EXIF leave their shutters as TODOs that validate reports") {
  const fs::path dir = work_dir("relight_init_noexif");
  io::WriteOptions w;
  w.png_bit_depth = 8;
  io::write_image(dir / "scene_0.png", Image(8, 6, 3, 0.2f), w);
  io::write_image(dir / "scene_1.png", Image(8, 6, 3, 0.6f), w);
  io::write_image(dir / "other_0.png", Image(8, 6, 3, 0.4f), w);
  Grouping g;
  std::vector<Picture> pictures;
  const InitResult r = init(dir, CaptureKind::office_room, g, pictures);
  CHECK(r.todos == 5);  // three shutters and two circles (no ball seen: one probe line each)
  manifest::Problems problems;
  CHECK_FALSE(manifest::check_capture(dir / "capture.yaml", problems));
  REQUIRE(problems.items.size() == 5);
  bool shutter_named = false;
  for (const auto& p : problems.items)
    if (p.message.find("exposure time of scene_1.png") != std::string::npos) {
      shutter_named = true;
      CHECK(p.loc.line == line_of(r.yaml, "scene_1.png"));
    }
  CHECK(shutter_named);
  fs::remove_all(dir);
}

TEST_CASE("a light stage: pictures by index, its directions file found") {
  const fs::path dir = work_dir("relight_init_stage");
  io::WriteOptions w;
  w.png_bit_depth = 8;
  for (int i = 0; i < 5; ++i)  // written out of order on purpose
    io::write_image(dir / fmt::format("obj.{}.png", (i * 3) % 5), Image(8, 6, 3, 0.1f * (i + 1)),
                    w);
  io::write_image(dir / "obj.mask.png", Image(8, 6, 1, 1.0f), w);
  {
    std::ofstream f(dir / "lights.txt");
    f << "5\n0 0 1\n0.5 0 0.866\n-0.5 0 0.866\n0 0.5 0.866\n0 -0.5 0.866\n";
  }
  Grouping g;
  std::vector<Picture> pictures;
  const InitResult r = init(dir, CaptureKind::light_stage, g, pictures);
  REQUIRE(g.light_stage);
  CHECK(g.light_stage->pattern == "obj.{i}.png");
  CHECK(g.light_stage->images.size() == 5);
  REQUIRE(g.object_mask);
  CHECK(r.todos == 0);
  CHECK(r.yaml.find("directions: 'lights.txt'  # found: 5 directions") != std::string::npos);
  manifest::Problems problems;
  const auto m = manifest::check_capture(dir / "capture.yaml", problems);
  REQUIRE_MESSAGE(m, problems.str());
  REQUIRE(m->light_stage);
  CHECK(m->light_stage->images.size() == 5);

  // Without the directions file: a TODO at the directions line.
  fs::remove(dir / "lights.txt");
  fs::remove(dir / "capture.yaml");
  const InitResult r2 = init(dir, CaptureKind::light_stage, g, pictures);
  CHECK(r2.todos == 1);
  manifest::Problems p2;
  CHECK_FALSE(manifest::check_capture(dir / "capture.yaml", p2));
  REQUIRE(p2.items.size() == 1);
  CHECK(p2.items[0].loc.line == line_of(r2.yaml, "directions: TODO"));
  fs::remove_all(dir);
}

TEST_CASE("a mirror ball in the object's picture: math::find_mirror_ball's candidate is named") {
  // A real env map (studio) as a chrome ball of radius 30 at (100, 58) on a textured wall.
  const fs::path dir = work_dir("relight_init_inframe");
  const Image env = io::read_image(fs::path(RELIGHT_SOURCE_DIR) / "captures" / "envmaps" /
                                   "studio_small_03_256.hdr");
  const Image ball = math::ball_from_latlong(env, 60);
  Image pic(160, 120, 3);
  for (int y = 0; y < pic.height; ++y)
    for (int x = 0; x < pic.width; ++x)
      for (int c = 0; c < 3; ++c)
        pic.at(x, y, c) = 0.05f + 0.01f * static_cast<float>((x / 8 + y / 8) % 3);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x)
      if (std::hypot(x + 0.5 - 30, y + 0.5 - 30) < 30)
        for (int c = 0; c < 3; ++c) pic.at(70 + x, 28 + y, c) = ball.at(x, y, c);
  io::write_image(dir / "lamp_0.exr", pic);
  io::write_image(dir / "window_0.exr", pic);
  Grouping g;
  std::vector<Picture> pictures;
  const InitResult r = init(dir, CaptureKind::office_room, g, pictures);
  // The detector finds this ball but scores it 0.34, below the 0.6 init writes as found (the
  // Memorial church's arch, with no ball, scores 0.38): the circle is a TODO whose comment
  // names the candidate, for the user to copy.
  const std::size_t at = r.yaml.find("the best candidate [");
  REQUIRE(at != std::string::npos);
  double cx = 0, cy = 0, rr = 0;
  REQUIRE(std::sscanf(r.yaml.c_str() + at, "the best candidate [%lf, %lf, %lf]", &cx, &cy, &rr) == 3);
  MESSAGE("candidate (" << cx << ", " << cy << ") r " << rr << "; true (100, 58) r 30");
  // The detector's own accuracy is tested with it (tests/unit/math/ball_detect_test.cpp); here:
  // init reports its circle, and it is the ball (within 3 px and 10% of the radius).
  CHECK(std::hypot(cx - 100, cy - 58) < 3.0);
  CHECK(std::abs(rr - 30) < 3.0);
  manifest::Problems problems;
  CHECK_FALSE(manifest::check_capture(dir / "capture.yaml", problems));
  CHECK(problems.str().find("copy it here if it is the ball") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("shutter times are written as cameras show them") {
  CHECK(shutter_text(1.0 / 60) == "1/60");
  CHECK(shutter_text(1.0 / 4000) == "1/4000");
  CHECK(shutter_text(0.3) == "0.3");
  CHECK(shutter_text(2.0) == "2");
  CHECK(manifest::parse_shutter(shutter_text(1.0 / 3)) == doctest::Approx(1.0 / 3));
  CHECK(name_prefix("IMG_0012.JPG") == "IMG");
  CHECK(name_prefix("window_full_2.dng") == "window_full");
}
