// EXIF exposure reading (libexiv2, io/exif.h) on a picture whose EXIF block the test writes itself.
#include <doctest/doctest.h>

#include <filesystem>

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

TEST_CASE("a picture without EXIF gives nothing; a missing file is a user error") {
  const auto p = temp_png("no_exif.png");
  const ExposureSettings s = read_exif_exposure(p);
  CHECK_FALSE(s.shutter);
  CHECK_FALSE(s.aperture);
  CHECK_FALSE(s.iso);
  std::filesystem::remove(p);
  CHECK_THROWS_WITH_AS(read_exif_exposure("/nonexistent/x.jpg"),
                       doctest::Contains("/nonexistent/x.jpg"), UserError);
}
