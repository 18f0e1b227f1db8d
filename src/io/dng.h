#pragma once
/// A minimal DNG writer: a linear RGB image sampled on an RGGB Bayer mosaic and stored as an
/// uncompressed 16-bit CFA DNG (DNG 1.4 tags: black and white levels, as-shot neutral, a colour
/// matrix that makes the camera's colours linear sRGB, exposure time, f-number, ISO and capture
/// time in IFD 0). It is what `synth --raw` writes and what the RAW tests read back through
/// LibRaw (io/raw.h) and dcraw: a RAW file the project can make without a camera.
#include <array>
#include <filesystem>
#include <string>

#include "math/image.h"

namespace relight::io {

/// How write_dng() turns linear values into sensor codes.
struct DngOptions {
  int black = 256;   ///< black level (code)
  int white = 4095;  ///< white level (code), > black, <= 65535
  /// The camera's response to white (R, G, B; green 1): raw = linear * neutral, so a reader
  /// that applies the as-shot white balance (multipliers 1 / neutral) gets `linear` back.
  std::array<double, 3> as_shot_neutral{0.5, 1.0, 0.8};
  /// The camera's response to daylight (D65) white (R, G, B; green 1): ColorMatrix1's rows
  /// (XYZ -> linear sRGB) are scaled by it, so a reader's daylight multipliers are
  /// 1 / daylight_neutral and its colour conversion stays sRGB.
  std::array<double, 3> daylight_neutral{1.0, 1.0, 1.0};
  double shutter = 0;             ///< seconds (written when > 0)
  double aperture = 0;            ///< f-number (written when > 0)
  double iso = 0;                 ///< written when > 0
  std::string date_time;          ///< "YYYY:MM:DD HH:MM:SS" (written when not empty)
};

/// Writes `linear` (3 channels; 1.0 = the white level on the green channel) as a Bayer DNG:
/// pixel (x, y) keeps channel R, G or B of the RGGB pattern, code = black + v * neutral_c *
/// (white - black), rounded and clipped to [black, white]. Width and height must be even.
/// Atomic like write_image; throws UserError naming the file on a bad image or options.
void write_dng(const std::filesystem::path& path, const Image& linear, const DngOptions& options);

}  // namespace relight::io
