#pragma once
/// Exposure data from a picture's EXIF block (libexiv2): exposure time, f-number and ISO. Used
/// by the capture manifest (a bracket without a shutter takes its EXIF exposure time) and
/// before planning (aperture and ISO the manifest leaves out, shutters to check; the manifest
/// wins when both are given: math::reconcile_exposure).
#include <filesystem>
#include <optional>

#include "math/exposure.h"

namespace relight::io {

/// What a picture's EXIF block says; each value is unset when absent, zero or not finite.
struct ExifExposure {
  std::optional<double> exposure_time;  ///< Exif.Photo.ExposureTime, seconds
  std::optional<double> f_number;       ///< Exif.Photo.FNumber
  std::optional<double> iso;            ///< Exif.Photo.ISOSpeedRatings
};

/// Reads the exposure data of `path` (JPEG, TIFF, PNG and the other formats exiv2 knows); a
/// picture without EXIF gives all three unset. Throws UserError naming the file when it does
/// not exist or exiv2 cannot open or parse it.
ExifExposure read_exif(const std::filesystem::path& path);

/// read_exif as exposure settings: shutter = exposure time, aperture = f-number, ISO.
math::ExposureSettings read_exif_exposure(const std::filesystem::path& path);

}  // namespace relight::io
