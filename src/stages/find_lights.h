#pragma once
/// Incoming light directions of an office-room condition from its lat-long probe (thesis 5.5):
/// manual points and rectangles (5.5.1), importance sampling by the inverse CDF of intensity x
/// solid angle plus k-means on the sphere (5.5.2), the energy median of 5.5.3 (the pixel where
/// the running sum of normalised energy, scanned left to right and top to bottom, first reaches
/// one half) and the true energy centroid direction (the normalised energy-weighted mean
/// direction). Directions are unit vectors from the object toward the light (DESIGN frame).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "math/image.h"
#include "math/vec.h"
#include "stages/stage.h"

namespace relight::stages {

/// A manual light selection on a lat-long probe (pixels of the probe, top row 0).
struct ManualLight {
  enum class Kind { direction, pixel, rect } kind = Kind::direction;
  double theta = 0.0, phi = 0.0;  ///< radians (Kind::direction), DESIGN's spherical frame
  double x = 0.0, y = 0.0;        ///< pixel coordinates of a point, or a rectangle's corner
  double w = 0.0, h = 0.0;        ///< rectangle size in pixels (Kind::rect)
};

/// Directions of manual selections on a W x H map: a pixel gives the direction through its
/// centre, a rectangle the direction through its centre (the thesis's bounding-box centre).
/// Throws UserError when a pixel or rectangle lies outside the map or a rectangle is empty.
std::vector<math::Vec3> manual_light_directions(const std::vector<ManualLight>& lights, int width,
                                                int height);

/// Lights found by importance sampling and k-means.
struct SampledLights {
  std::vector<math::Vec3> directions;  ///< cluster centres
  std::vector<double> energy_share;    ///< fraction of the samples in each cluster
};

/// Draws `samples` directions from `map` (seeded) and clusters them into `clusters` centres.
/// An all-black map gives no lights.
SampledLights importance_lights(const Image& map, int samples, int clusters, std::uint64_t seed);

/// The energy median of thesis 5.5.3 (intensity = mean of the colour channels, times the
/// pixel's solid angle as DESIGN requires for every sum over a lat-long map): the direction of
/// the first pixel, in row-major order, at which the cumulative normalised energy reaches 0.5.
/// std::nullopt when the map holds no energy.
std::optional<math::Vec3> energy_median_direction(const Image& map);

/// The energy centroid: normalize(sum_p I_p Omega_p d_p). std::nullopt when the map holds no
/// energy or the weighted mean vector vanishes (energy spread evenly in opposite directions).
std::optional<math::Vec3> energy_centroid_direction(const Image& map);

/// Stage `find_lights`. Inputs: "probes" (one lat-long probe per condition, in condition
/// order). Params: method (manual | importance | median | centroid), conditions (list, one
/// object per probe: {"id": text, "lights": [{"theta", "phi"} | {"pixel": [x, y]} |
/// {"rect": [x, y, w, h]}], "clusters": n}), samples (4096), clusters (default per condition,
/// 1), seed (1). Outputs: directions.json (LightSet, every light of every condition in order,
/// intensities 1) and lights.json ({"condition": [index per light], "method", "ids"}).
/// Throws UserError naming the condition when its probe holds no energy (nothing to find) or a
/// manual condition lists no light.
void run_find_lights(const StageIO& io);

}  // namespace relight::stages
