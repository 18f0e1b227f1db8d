// EXIF exposure reading (libexiv2, io/exif.h) on a picture whose EXIF block the test writes itself.
#include <doctest/doctest.h>

#include <filesystem>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>
#pragma GCC diagnostic pop

#include "base/error.h"
#include "io/image_io.h"
#include "io/exif.h"

using namespace relight;
using namespace relight::io;
using relight::math::ExposureSettings;

namespace {

std::filesystem::path temp_png(const char* name) {
  const auto dir = std::filesystem::temp_directory_path() / "relight_office_exif";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  io::write_image(p, Image(4, 2, 3, 0.5f), {io::ExrPixelType::float32, 8});
  return p;
}

}  // namespace

TEST_CASE("EXIF shutter, aperture and ISO are read back") {
  const auto p = temp_png("with_exif.png");
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  {
    Exiv2::Image::AutoPtr im = Exiv2::ImageFactory::open(p.string());
    im->readMetadata();
    Exiv2::ExifData data;
    data["Exif.Photo.ExposureTime"] = Exiv2::URational(1, 60);
    data["Exif.Photo.FNumber"] = Exiv2::URational(56, 10);
    data["Exif.Photo.ISOSpeedRatings"] = uint16_t(400);
    im->setExifData(data);
    im->writeMetadata();
  }
#pragma GCC diagnostic pop
  const ExposureSettings s = read_exif_exposure(p);
  REQUIRE(s.shutter);
  CHECK(*s.shutter == doctest::Approx(1.0 / 60));
  REQUIRE(s.aperture);
  CHECK(*s.aperture == doctest::Approx(5.6));
  REQUIRE(s.iso);
  CHECK(*s.iso == doctest::Approx(400));
  std::filesystem::remove(p);
}

TEST_CASE("a picture without EXIF gives nothing, a missing file is a user error") {
  const auto p = temp_png("no_exif.png");
  const ExposureSettings s = read_exif_exposure(p);
  CHECK_FALSE(s.shutter);
  CHECK_FALSE(s.aperture);
  CHECK_FALSE(s.iso);
  std::filesystem::remove(p);
  CHECK_THROWS_WITH_AS(read_exif_exposure("/nonexistent/x.jpg"),
                       doctest::Contains("/nonexistent/x.jpg"), UserError);
}

TEST_CASE("exiv2's log of a broken Canon maker note becomes one warning line naming the file") {
  // An ordinary Canon JPEG whose maker note exiv2 cannot parse: exiv2 logs
  // "Directory Canon with 5632 entries considered invalid; not read." (on stderr, by default).
  const auto dir = std::filesystem::temp_directory_path() / "relight_office_exif";
  std::filesystem::create_directories(dir);
  const auto p = dir / "canon_makernote.jpg";
  REQUIRE(cv::imwrite(p.string(), cv::Mat(12, 16, CV_8UC3, cv::Scalar(90, 90, 90))));
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  {
    Exiv2::Image::AutoPtr im = Exiv2::ImageFactory::open(p.string());
    im->readMetadata();
    Exiv2::ExifData data;
    data["Exif.Image.Make"] = "Canon";
    data["Exif.Image.Model"] = "Canon EOS 5D";
    data["Exif.Photo.ExposureTime"] = Exiv2::URational(1, 60);
    data["Exif.Photo.DateTimeOriginal"] = "2026:12:17 06:30:05";
    Exiv2::byte note[64];
    for (auto& b : note) b = 0x16;
    note[0] = 0x00;  // an IFD count of 0x1600 = 5632 entries
    data["Exif.Photo.MakerNote"] =
        Exiv2::DataValue(note, sizeof note, Exiv2::invalidByteOrder, Exiv2::undefined);
    im->setExifData(data);
    im->writeMetadata();
  }
#pragma GCC diagnostic pop
  std::ostringstream captured;
  std::streambuf* old = std::cerr.rdbuf(captured.rdbuf());
  ExifExposure e;
  ExifExposure again;
  try {
    e = read_exif(p);
    again = read_exif(p);
  } catch (...) {
    std::cerr.rdbuf(old);
    throw;
  }
  std::cerr.rdbuf(old);
  CHECK(captured.str().empty());  // nothing printed by the library itself
  REQUIRE(e.exposure_time);
  CHECK(*e.exposure_time == doctest::Approx(1.0 / 60));
  CHECK(e.camera == "Canon EOS 5D");
  REQUIRE(e.capture_time);
  CHECK(*e.capture_time == doctest::Approx(1797489005.0));  // 2026-12-17 06:30:05 UTC
  REQUIRE_FALSE(e.library_messages.empty());
  CHECK(e.library_messages.front().find("Directory Canon with 5632 entries") != std::string::npos);
  const auto line = exif_library_warning(p, e);
  REQUIRE(line);
  CHECK(line->find(p.string()) == 0);
  CHECK(line->find("Directory Canon") != std::string::npos);
  CHECK(line->find("exposure time") != std::string::npos);
  CHECK(line->find('\n') == std::string::npos);
  CHECK_FALSE(exif_library_warning(p, again));  // once per file
  std::filesystem::remove(p);
}

TEST_CASE("EXIF lens: FocalLength, FocalLengthIn35mmFilm and the sensor width") {
  const auto p = temp_png("lens.png");  // 4 x 2 pixels
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  auto write = [&](bool pixel_dimension, int unit) {
    Exiv2::Image::AutoPtr im = Exiv2::ImageFactory::open(p.string());
    im->readMetadata();
    Exiv2::ExifData data;
    data["Exif.Photo.FocalLength"] = Exiv2::URational(235, 10);
    data["Exif.Photo.FocalLengthIn35mmFilm"] = uint16_t(35);
    data["Exif.Photo.FocalPlaneXResolution"] = Exiv2::URational(6000, 9);  // per unit
    if (unit > 0) data["Exif.Photo.FocalPlaneResolutionUnit"] = uint16_t(unit);
    if (pixel_dimension) data["Exif.Photo.PixelXDimension"] = uint32_t(6000);
    im->setExifData(data);
    im->writeMetadata();
  };
#pragma GCC diagnostic pop
  write(true, 3);  // 6000 px at 666.7 px per cm: 9 cm = 90 mm
  ExifExposure e = read_exif(p);
  REQUIRE(e.focal_mm);
  CHECK(*e.focal_mm == doctest::Approx(23.5));
  REQUIRE(e.focal_35mm);
  CHECK(*e.focal_35mm == doctest::Approx(35));
  REQUIRE(e.sensor_width_mm);
  CHECK(*e.sensor_width_mm == doctest::Approx(90.0));
  write(true, 0);  // unit absent: inches (the EXIF default): 9 inch = 228.6 mm
  e = read_exif(p);
  REQUIRE(e.sensor_width_mm);
  CHECK(*e.sensor_width_mm == doctest::Approx(228.6));
  write(false, 4);  // no PixelXDimension: the picture's own 4 px at 666.7 px per mm
  e = read_exif(p);
  REQUIRE(e.sensor_width_mm);
  CHECK(*e.sensor_width_mm == doctest::Approx(4 * 9.0 / 6000));
  std::filesystem::remove(p);
}
