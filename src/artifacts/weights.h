#pragma once
/// The weights artifact: one RGB weight per rotation of the env map and per light (or basis
/// condition), written by `integrate`, `lighting_basis` and `optimise`, read by `relight`,
/// `optimise`, `truth` and the report.
///
/// On disk, two files in one folder:
///  - weights.rla: f32 array blob [K, N, 3] (io/image_io.h), K rotations (frames), N lights,
///    3 colour channels R, G, B; element (k, i, c) at (k * N + i) * 3 + c. Units: radiance x sr
///    (the env map integrated over the light's cell or mask, thesis eq. 4.3 and 5.9), divided or
///    multiplied by the light's intensity as the integration chose; every value finite.
///  - weights.json: {"angles_deg": [K numbers]}: frame k's env-map rotation about +y, degrees
///    (DESIGN "Conventions": L_a(theta, phi) = L(theta, phi - a)).
/// Near lights (math/near_light.h) add a grid of GX x GY anchor points on the surface plane,
/// at world x = x0 + (x1 - x0) ax / (GX - 1), y = y1 - (y1 - y0) ay / (GY - 1); each anchor
/// has its own weights (its own light directions and cells, divided by the lights' gains
/// there), and a pixel's weights are the bilinear blend of the four anchors around its world
/// (x, y) (clamped to the grid). Then weights.rla is [1 + A, K, N, 3]: slab 0 the weights at
/// the reference point (what a consumer that knows nothing of anchors uses), slab 1 + a
/// anchor a = ay GX + ax; weights.json adds "near": {"grid": [GX, GY], "x": [x0, x1],
/// "y": [y0, y1], "geometry": {view_width, centre, plane: {point, normal}}}.
#include <filesystem>
#include <optional>
#include <vector>

#include "math/near_light.h"

namespace relight::artifacts {

/// Weights of K rotations x N lights x 3 channels: w[(k * N + i) * 3 + c], in radiance x sr
/// (point/angular) divided or multiplied by the light's intensity per the options.
/// The anchor grid of near-light weights (file comment).
struct WeightAnchors {
  int grid_x = 0, grid_y = 0;   ///< GX, GY >= 2
  double x0 = 0, x1 = 0;        ///< world x of the first and last anchor column
  double y0 = 0, y1 = 0;        ///< world y of the last and first anchor row (y1 on top)
  math::NearGeometry geometry;  ///< where the pixels lie
  /// anchor a's weights: w[((a * K + k) * N + i) * 3 + c]
  std::vector<double> w;
  int count() const { return grid_x * grid_y; }
};

struct Weights {
  int rotations = 0;
  int lights = 0;
  std::vector<double> angles_deg;  ///< the rotation of each frame, degrees
  std::vector<double> w;
  std::optional<WeightAnchors> anchors;  ///< near lights only

  /// Weight of rotation k, light i, channel c (0 = R, 1 = G, 2 = B); indices in range.
  double at(int k, int i, int c) const {
    return w[(static_cast<std::size_t>(k) * lights + i) * 3 + c];
  }
};

/// Writes weights.rla (f32 array [K, N, 3], values rounded to float) and weights.json
/// ({"angles_deg": [...]}) into `dir` (atomic writes). Throws UserError naming weights.rla when
/// a weight is not finite (before or after the rounding to float).
void write_weights(const std::filesystem::path& dir, const Weights& weights);

/// Reads what write_weights wrote: `rla` (weights.rla) and `json` (weights.json). Throws
/// UserError naming the file when it is missing, damaged or short, is not an f32 array
/// [rotations, lights, 3] or holds a value that is not finite, is not {"angles_deg": [numbers]}, or
/// when the angle count differs from the rotation count.
Weights read_weights(const std::filesystem::path& rla, const std::filesystem::path& json);

}  // namespace relight::artifacts
