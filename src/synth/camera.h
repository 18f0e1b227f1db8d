#pragma once
/// The simulated camera of the synthetic captures: standard 1/3-stop shutter speeds as a
/// camera shows them, Program-mode metering, automatic exposure bracketing, and the LDR
/// pipeline (exposure, shot and read noise, clipping, a response curve, 8-bit quantisation).
///
/// Sensor model: the linear sensor value of a pixel of radiance L is
///   s = L * t * (ISO / 100) * (8 / N)^2        (t seconds, N the f-number),
/// so at f/8 and ISO 100, s = L t; s = 1 is full scale (clipping). Noise is added to s:
/// shot noise of variance s / full_well and read noise of standard deviation read_noise.
/// The nominal shutter values (1/15, 1/13, 0.3, ...) are the exposure times used, so the
/// ratios a pipeline computes from the manifest's strings are the true ones.
#include <cstdint>
#include <string>
#include <vector>

#include "math/image.h"

namespace relight::synth {

/// A shutter speed as a camera shows it ("1/15", "0.3\"", "2\"") and its duration.
struct ShutterSpeed {
  std::string label;  ///< the manifest string
  double seconds = 0.0;
};

/// The standard 1/3-stop ladder from 1/4000 s to 30 s, in increasing duration (52 values).
const std::vector<ShutterSpeed>& shutter_ladder();

/// Index in shutter_ladder() of the value nearest to `seconds` in stops (log2), clamped to
/// the ladder's ends.
int nearest_shutter_index(double seconds);

/// Camera response used to encode code values.
enum class Encoding {
  srgb,     ///< IEC 61966-2-1 sRGB curve
  gamma22,  ///< code = s^(1 / 2.2)
};

/// Settings of one simulated exposure.
struct ExposureSettings {
  double shutter = 1.0 / 60.0;  ///< seconds
  double aperture = 8.0;        ///< f-number
  double iso = 100.0;
  double full_well = 20000.0;  ///< electrons at full scale (shot noise variance s / full_well)
  double read_noise = 5e-4;    ///< standard deviation of additive noise, in full-scale units
  bool noise = true;           ///< false: an ideal, noise-free exposure (tests)
  Encoding encoding = Encoding::srgb;
};

/// Sensor value per unit radiance for `settings` (t ISO/100 (8/N)^2).
double exposure_gain(const ExposureSettings& settings);

/// Program-mode metering: the ladder index whose exposure brings the mean sensor value of
/// `radiance` (mean over pixels and channels) closest to `target` (in stops). Apertures and
/// ISO are those of `settings`. An all-black image gives the longest shutter.
int program_shutter_index(const Image& radiance, const ExposureSettings& settings,
                          double target = 0.18);

/// One LDR picture of `radiance` (linear, 1/3/4 channels): sensor values with noise, clipped
/// to [0, 1], encoded and quantised to 8 bits. Returns code values k / 255 (ready for
/// io::write_image with 8-bit PNG). The noise is a pure function of (seed, stream, pixel).
Image expose_ldr(const Image& radiance, const ExposureSettings& settings, std::uint64_t seed,
                 std::uint64_t stream);

/// One RAW picture of `radiance`: the linear sensor values of expose_ldr (same noise), clipped
/// to [0, 1], neither encoded nor quantised (io::write_dng quantises to the DNG's levels).
Image expose_raw(const Image& radiance, const ExposureSettings& settings, std::uint64_t seed,
                 std::uint64_t stream);

/// The inverse of the encoding for a code value in [0, 1] (no noise, no clipping undone).
double linear_from_code(double code, Encoding encoding);

}  // namespace relight::synth
