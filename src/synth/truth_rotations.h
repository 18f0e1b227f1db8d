#pragma once
/// Truth for many rotations of one env map at once (issue 16, item 5): a rotation about +y is
/// a shift in phi of the lat-long map, so each object pixel's radiance for every rotation is
/// one circular cross-correlation per map row between the map and the pixel's BRDF-weighted
/// kernel (shading.h's model: Lambert plus the horizon-clipped normalised Phong lobe), summed
/// over rows. Done by FFT: the map's rows are transformed once; per pixel, its kernel rows
/// (only the rows the hemisphere and the lobe reach) are transformed, multiplied and summed,
/// and one inverse transform gives the pixel under N equally spaced rotations. A rotation
/// between two of them is interpolated linearly.
///
/// The map's pixels are constant-radiance patches (what a lat-long file means), integrated by
/// the midpoint rule on F x G sub-samples per pixel: F = ceil(min_shifts / W) sub-columns, so
/// N = W F shifts of at most 360 / min_shifts degrees, and G = ceil(min_rows / H) sub-rows. A
/// tiny map (16 x 8) is thus integrated as its patches, not as 128 point lights. With F = G = 1
/// it is the point-sampled sum of shade_env's EnvMethod::exact, at the N shifts, to double
/// rounding; between shifts the radiance is interpolated linearly.
/// tests/unit/synth/truth_rotations_test.cpp checks both against the brute force. Cost: per
/// object pixel, one forward FFT of length N per map row its hemisphere or lobe reaches and
/// one inverse per channel, whatever the number of rotations; memory: the frames.
#include <functional>
#include <string>
#include <vector>

#include "math/image.h"
#include "synth/raster.h"

namespace relight::synth {

/// Options of render_rotations.
struct RotationTruthOptions {
  /// At least this many equally spaced shifts per turn (N = W * ceil(min_shifts / W)).
  int min_shifts = 720;
  /// At least this many sub-rows over the map's height (G = ceil(min_rows / H)).
  int min_rows = 360;
  /// Called now and then with the fraction of object pixels done, from the worker threads
  /// (so it must be thread-safe); may be empty.
  std::function<void(double)> progress;
};

/// Radiance images of `surface` (3 channels, 0 outside the objects) lit by `envmap` (3
/// channels, linear, DESIGN's lat-long at its own full resolution) rotated about +y by each
/// of `rotations` (radians, L_a(theta, phi) = L(theta, phi - a)). Throws UserError starting
/// with `env_name` for a map with negative or non-finite values or not 3 channels.
std::vector<Image> render_rotations(const SurfaceBuffer& surface, const Image& envmap,
                                    const std::vector<double>& rotations,
                                    const std::string& env_name,
                                    const RotationTruthOptions& options = {});

}  // namespace relight::synth
