#pragma once
/// Exposure settings from a picture's EXIF block (libexiv2): shutter time, f-number and ISO,
/// for captures whose manifest leaves them out (the manifest wins when both are given; see
/// reconcile_exposure in exposure_scale.h).
#include <filesystem>

#include "stages/exposure_scale.h"

namespace relight::stages {

/// Reads Exif.Photo.ExposureTime (seconds), Exif.Photo.FNumber and Exif.Photo.ISOSpeedRatings
/// from `path` (JPEG, TIFF, PNG and the other formats exiv2 knows). Values that are absent,
/// zero or not finite are left unset; a picture without EXIF gives all three unset. Throws
/// UserError naming the file when it cannot be opened or exiv2 cannot parse it.
ExposureSettings read_exif_exposure(const std::filesystem::path& path);

}  // namespace relight::stages
