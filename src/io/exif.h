#pragma once
/// Exposure data from a picture's EXIF block (libexiv2; camera RAW files through libraw):
/// exposure time, f-number and ISO. Used by the capture manifest (a bracket without a shutter
/// takes its EXIF exposure time) and before planning (aperture and ISO the manifest leaves
/// out, shutters to check; the manifest wins when both are given: math::reconcile_exposure).
///
/// exiv2's own log (it prints lines such as "Error: Directory Canon with 5632 entries
/// considered invalid; not read." for maker notes it cannot parse) never reaches the terminal:
/// read_exif() collects it per call and exif_library_warning() turns it into one line naming
/// the file, once per file per process.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "math/exposure.h"

namespace relight::io {

/// What a picture's EXIF block says; each value is unset when absent, zero or not finite.
struct ExifExposure {
  std::optional<double> exposure_time;  ///< Exif.Photo.ExposureTime, seconds
  std::optional<double> f_number;       ///< Exif.Photo.FNumber
  std::optional<double> iso;            ///< Exif.Photo.ISOSpeedRatings
  std::optional<double> capture_time;   ///< DateTimeOriginal (seconds since 1970, as if UTC)
  std::string camera;                   ///< Make and Model ("" when absent)
  /// The lens (math::BallView's field of view when the manifest gives none):
  std::optional<double> focal_mm;       ///< Exif.Photo.FocalLength, mm
  std::optional<double> focal_35mm;     ///< Exif.Photo.FocalLengthIn35mmFilm, mm
  /// Sensor width, mm: the picture's width in pixels (Exif.Photo.PixelXDimension, else the
  /// image's own) over Exif.Photo.FocalPlaneXResolution (in its FocalPlaneResolutionUnit:
  /// 2 inch, 3 cm, 4 mm; default inch).
  std::optional<double> sensor_width_mm;
  /// What the metadata library logged while reading (exiv2 warnings and errors), in order.
  std::vector<std::string> library_messages;
};

/// Reads the exposure data of `path` (JPEG, TIFF, PNG and the other formats exiv2 knows; RAW
/// files through libraw's metadata); a picture without EXIF gives all values unset. Throws
/// UserError naming the file when it does not exist or cannot be opened or parsed.
ExifExposure read_exif(const std::filesystem::path& path);

/// read_exif as exposure settings: shutter = exposure time, aperture = f-number, ISO.
math::ExposureSettings read_exif_exposure(const std::filesystem::path& path);

/// One line naming `path` that sums up `exif.library_messages` ("x.jpg: the EXIF reader
/// (exiv2) reported 6 problems, first: ...; exposure data read: ..."), or nullopt when there
/// are none or this process already returned the line for `path` (thread-safe).
std::optional<std::string> exif_library_warning(const std::filesystem::path& path,
                                                const ExifExposure& exif);

}  // namespace relight::io
