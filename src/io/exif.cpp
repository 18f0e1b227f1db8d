#include "io/exif.h"

#include <cmath>
#include <optional>
#include <string>

#include "io/input_file.h"

// exiv2 0.27's API hands out std::auto_ptr, deprecated since C++11.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

#include "base/error.h"

namespace relight::io {

namespace {

std::optional<double> positive(const Exiv2::ExifData& data, const char* key) {
  const auto it = data.findKey(Exiv2::ExifKey(key));
  if (it == data.end() || it->count() == 0) return std::nullopt;
  const Exiv2::Rational r = it->toRational(0);
  double v =
      r.second != 0 ? static_cast<double>(r.first) / r.second : static_cast<double>(it->toFloat(0));
  if (!(v > 0.0) || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

ExifExposure read_exif(const std::filesystem::path& path) {
  if (auto why = input_file_problem(path, "an image file"))
    fail("{}: cannot read EXIF data: {}", path.string(), *why);
  try {
    Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path.string());
    if (image.get() == nullptr) fail("{}: exiv2 cannot open this file", path.string());
    image->readMetadata();
    const Exiv2::ExifData& data = image->exifData();
    ExifExposure s;
    if (data.empty()) return s;
    s.exposure_time = positive(data, "Exif.Photo.ExposureTime");
    s.f_number = positive(data, "Exif.Photo.FNumber");
    s.iso = positive(data, "Exif.Photo.ISOSpeedRatings");
    return s;
  } catch (const Exiv2::AnyError& e) {
    fail("{}: cannot read EXIF data: {}", path.string(), e.what());
  }
}

math::ExposureSettings read_exif_exposure(const std::filesystem::path& path) {
  const ExifExposure e = read_exif(path);
  return {e.exposure_time, e.f_number, e.iso};
}

}  // namespace relight::io
#pragma GCC diagnostic pop
