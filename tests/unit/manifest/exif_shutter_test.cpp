// Brackets without 'shutter' take the picture's EXIF exposure time (issue 6, item 2): JPEG and
// TIFF brackets whose EXIF blocks this test writes itself (libexiv2), and a PNG without one.
#include <doctest/doctest.h>

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>
#pragma GCC diagnostic pop

#include "base/error.h"
#include "base/files.h"
#include "io/exif.h"
#include "manifest/capture.h"

namespace fs = std::filesystem;
using namespace relight;

namespace {

fs::path work_dir() {
  const fs::path d = fs::temp_directory_path() /
                     fs::path(temporary_path_beside("relight_exif_shutter").filename());
  fs::create_directories(d);
  return d;
}

// An 8-bit picture (JPEG or TIFF by extension) with EXIF exposure data when t > 0.
void write_picture(const fs::path& p, int grey, double t_num, double t_den, double f_number,
                   int iso) {
  cv::Mat m(12, 16, CV_8UC3, cv::Scalar(grey, grey, grey));
  REQUIRE(cv::imwrite(p.string(), m));
  if (t_num <= 0) return;
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  Exiv2::Image::AutoPtr im = Exiv2::ImageFactory::open(p.string());
  im->readMetadata();
  Exiv2::ExifData data;
  data["Exif.Photo.ExposureTime"] =
      Exiv2::URational(static_cast<std::uint32_t>(t_num), static_cast<std::uint32_t>(t_den));
  data["Exif.Photo.FNumber"] = Exiv2::URational(static_cast<std::uint32_t>(f_number * 10), 10);
  data["Exif.Photo.ISOSpeedRatings"] = static_cast<std::uint16_t>(iso);
  im->setExifData(data);
  im->writeMetadata();
#pragma GCC diagnostic pop
}

std::string capture_yaml(const std::string& brackets) {
  return "capture: exif_test\nconditions:\n  - id: ref\n    role: reference\n    brackets:\n" +
         brackets;
}

}  // namespace

TEST_CASE("brackets without a shutter take their EXIF exposure time (JPEG and TIFF)") {
  const fs::path d = work_dir();
  write_picture(d / "a.jpg", 40, 1, 250, 5.6, 200);
  write_picture(d / "b.jpg", 120, 1, 60, 5.6, 200);
  write_picture(d / "c.tif", 220, 2, 1, 5.6, 200);  // 2 s
  const io::ExifExposure e = io::read_exif(d / "c.tif");
  REQUIRE(e.exposure_time);
  CHECK(*e.exposure_time == doctest::Approx(2.0));
  write_file_atomic(d / "capture.yaml",
                    capture_yaml("      - {image: a.jpg}\n      - {image: b.jpg}\n"
                                 "      - {image: c.tif, shutter: '2\"'}\n"));
  const manifest::CaptureManifest m = manifest::load_capture(d / "capture.yaml");
  REQUIRE(m.conditions.size() == 1);
  const auto& b = m.conditions[0].brackets;
  REQUIRE(b.size() == 3);
  REQUIRE(b[0].shutter);
  CHECK(b[0].shutter_from_exif);
  CHECK(b[0].shutter->value == doctest::Approx(1.0 / 250));
  REQUIRE(b[1].shutter);
  CHECK(b[1].shutter->value == doctest::Approx(1.0 / 60));
  REQUIRE(b[2].shutter);
  CHECK_FALSE(b[2].shutter_from_exif);  // the manifest's own value
  CHECK(b[2].shutter->value == doctest::Approx(2.0));
  // The bracket's location stands in for the missing key (messages point at the bracket).
  CHECK(b[0].shutter->loc.line == 6);
  fs::remove_all(d);
}

TEST_CASE("a bracket with neither shutter nor EXIF is refused, naming file and field") {
  const fs::path d = work_dir();
  write_picture(d / "a.jpg", 40, 1, 250, 5.6, 200);
  write_picture(d / "plain.jpg", 120, 0, 0, 0, 0);  // no EXIF block
  write_file_atomic(d / "capture.yaml",
                    capture_yaml("      - {image: a.jpg}\n      - {image: plain.jpg}\n"));
  std::string message;
  try {
    (void)manifest::load_capture(d / "capture.yaml");
  } catch (const UserError& e) {
    message = e.what();
  }
  INFO(message);
  CHECK(message.find("capture.yaml:7:9") != std::string::npos);
  CHECK(message.find("conditions[0].brackets[1].shutter") != std::string::npos);
  CHECK(message.find("plain.jpg has no EXIF exposure time") != std::string::npos);
  CHECK(message.find("brackets[0]") == std::string::npos);  // a.jpg is fine
  fs::remove_all(d);
}

TEST_CASE("both shutter and stops is still an error, stops need no EXIF") {
  const fs::path d = work_dir();
  write_picture(d / "plain.jpg", 120, 0, 0, 0, 0);
  write_file_atomic(d / "both.yaml",
                    capture_yaml("      - {image: plain.jpg, shutter: 1/60, stops: 1}\n"));
  CHECK_THROWS_WITH_AS((void)manifest::load_capture(d / "both.yaml"),
                       doctest::Contains("found both"), UserError);
  write_file_atomic(d / "stops.yaml",
                    "capture: s\nconditions:\n  - id: ref\n    role: reference\n    shutter: 1/60\n"
                    "    brackets:\n      - {image: plain.jpg, stops: -2}\n"
                    "      - {image: plain.jpg, stops: 0}\n");
  const auto m = manifest::load_capture(d / "stops.yaml");
  CHECK_FALSE(m.conditions[0].brackets[0].shutter);
  fs::remove_all(d);
}
