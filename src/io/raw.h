#pragma once
/// Camera RAW files through LibRaw: read linear, never gamma-encoded. The sensor values have
/// the black level subtracted and are divided by (white level - black level), white-balanced
/// (the camera's as-shot multipliers, or the caller's), demosaiced (AHD) and converted from the
/// camera's colours to linear sRGB primaries with the file's colour matrix; 1.0 is the sensor's
/// white level on the channel with the smallest multiplier (usually green), so a
/// white-balanced channel may exceed 1 where others clip. No orientation flip is applied: the
/// pixels are as the sensor saw them (the EXIF orientation is ignored, as for JPEGs).
/// The exposure (shutter, aperture, ISO) comes from the RAW's own metadata.
#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "math/image.h"

namespace relight::io {

/// True when `path` names a camera RAW file by its extension (.dng, .cr2, .cr3, .nef, .arw,
/// .raf, .orf, .rw2, .pef, .srw, .nrw, .rwl, .3fr, .iiq, .x3f, .erf, .kdc, .mrw, .raw;
/// case-insensitive). DNG, CR2, NEF and ARW start like TIFF files: the extension decides.
bool is_raw_file(const std::filesystem::path& path);

/// What a RAW file's metadata says (all from LibRaw's parse of the file, no pixels decoded).
struct RawMetadata {
  int width = 0, height = 0;             ///< size of read_raw()'s image (pixels)
  std::optional<double> shutter;         ///< exposure time, seconds
  std::optional<double> aperture;        ///< f-number
  std::optional<double> iso;             ///< ISO speed
  std::optional<double> timestamp;       ///< capture time, seconds since 1970
  std::string camera;                    ///< make and model
  double black = 0, white = 0;           ///< black and white levels (sensor units)
  std::array<double, 3> as_shot{1, 1, 1};  ///< as-shot white balance multipliers (R, G, B)
  /// Daylight (D65) multipliers (R, G, B; green 1): LibRaw's, from the file's colour matrix.
  std::array<double, 3> daylight{1, 1, 1};
};

/// White balance of read_raw.
struct RawOptions {
  /// R, G, B multipliers (only their ratios count; the smallest becomes 1): nullopt = the
  /// camera's as-shot multipliers (or the daylight ones with `daylight`).
  std::optional<std::array<double, 3>> white_balance;
  /// With no `white_balance`: the daylight multipliers (RawMetadata::daylight) instead.
  bool daylight = false;
};

/// The multipliers (R, G, B, green 1) read_raw applies with `options` to a file whose metadata
/// is `m`. Throws UserError naming `what` when given multipliers are not positive and finite.
std::array<double, 3> raw_white_balance(const RawMetadata& m, const RawOptions& options,
                                        const std::string& what);

/// Reads the metadata of a RAW file. Throws UserError naming the file when LibRaw cannot open
/// or parse it.
RawMetadata read_raw_metadata(const std::filesystem::path& path);

/// Decodes a RAW file into a linear 3-channel image (see the file comment). Throws UserError
/// naming the file when it cannot be opened, parsed or decoded.
Image read_raw(const std::filesystem::path& path, const RawOptions& options = {});

}  // namespace relight::io
