#pragma once
/// Integration of the env map over the Voronoi cells: one RGB weight per light and rotation
/// (thesis 4.2.3, eq. 4.2-4.8).
///
/// Rotations. Rotating the env map by a about +y (L_a(theta, phi) = L(theta, phi - a), DESIGN
/// "Conventions") gives weights w_i(a) = sum over the pixels of cell i of L_a dOmega. This
/// module computes them by ROTATING THE DIRECTIONS instead: w_i(a) is the integral of the
/// unrotated map over the cell of the light rotated by -a, so the map is never resampled (no
/// interpolation blur) and the K rotations share their work: a rotation by s = a W / 2 pi
/// pixels = n + f (integer n, fraction f) reuses the cells computed at sub-pixel offset f,
/// shifted by n columns. There is one cell map per distinct fraction (one in all when W is a
/// multiple of K), then every rotation costs one pass over the map. `weights_rotating_map` is
/// the reference that rotates the map (circular linear interpolation); the two agree exactly
/// for whole-pixel shifts and to the interpolation error otherwise (tests pin both).
#include <array>
#include <filesystem>
#include <vector>

#include "artifacts/cells.h"
#include "artifacts/directions.h"
#include "artifacts/weights.h"
#include "math/image.h"
#include "stages/params.h"
#include "stages/stage.h"

namespace relight::stages {

/// How a cell's pixels are weighted.
enum class IntegrationKind {
  point,             ///< eq. 4.3-4.5: every pixel of the cell counts fully (Masselus et al.)
  gaussian_pixel,    ///< eq. 4.6-4.8: the thesis's 2-d Gaussian in map pixels around the
                     ///< light's pixel, exp(-(dx^2 + dy^2) / 2 var), dx wrapped around the seam;
                     ///< `pixel_variance` in (working-resolution pixels)^2
  gaussian_angular,  ///< exp((cos(angle to the light) - 1) / sigma^2): a Gaussian of width
                     ///< ~sigma radians on the sphere, right at seam and poles
};
// Both Gaussians weight the radiance inside each cell and keep its energy: per cell the kernel
// is scaled so that its solid-angle integral is the cell's solid angle (a constant map gives
// the point weights, at any width; relit frames keep the right brightness with normalise none).

/// How the lights' intensities enter the weights.
enum class IntensityUse {
  divide,    ///< weight / I: each image is divided by its light's intensity (physically right)
  multiply,  ///< weight * I, as the thesis's eq. 4.3 writes it
  ignore,    ///< intensities are not used
};

/// Options of the integration. Defaults: point integration, divide by the intensities.
struct IntegrateOptions {
  IntegrationKind kind = IntegrationKind::point;
  double pixel_variance = 300.0;  ///< gaussian_pixel: variance, pixels^2 (thesis uses 300)
  double angular_sigma = 0.1;     ///< gaussian_angular: width, radians
  IntensityUse intensities = IntensityUse::divide;
};

/// The per-pixel factor of `options.kind` on `cells` (sampled at u = i + 0.5 + u_offset), each
/// pixel's relative to the light of its cell: 1 for point; for the Gaussians the kernel scaled
/// per cell so that its solid-angle integral is the cell's solid angle (see the enum).
std::vector<float> kernel_factors(const artifacts::CellMap& cells, const artifacts::LightSet& lights,
                                  double u_offset, const IntegrateOptions& options);

/// Weights for every rotation in `angles_deg` (degrees about +y) of the RGB lat-long map
/// `envmap` (linear radiance) over the cells of `lights`, by rotating the directions (see the
/// file comment). `base_cells` (the cells at offset 0, e.g. from the voronoi stage) is reused
/// when given and must match the map's size. The map must have 3 channels (asserted). Skipped
/// lights get weight 0; lights of one direction share their cell's weight equally
/// (share_same_direction_weights, voronoi.h), in both functions.
artifacts::Weights integrate_weights(const Image& envmap, const artifacts::LightSet& lights,
                                     const std::vector<double>& angles_deg,
                                     const IntegrateOptions& options,
                                     const artifacts::CellMap* base_cells = nullptr);

/// Near lights (lights.near, math/near_light.h): the weights at the reference point (the
/// distant-light weights of lights.directions, what normalisation uses) plus a grid x grid
/// set of anchors on the surface plane covering the square view_width wide around the image
/// centre (artifacts/weights.h): each anchor integrated over the cells of the directions from
/// it to the lights and divided by the lights' inverse-square gains there, so a pixel's
/// blended weights take each light from where it is seen at that pixel. Pixels outside the
/// square (a portrait image's top and bottom) take the nearest anchor row.
artifacts::Weights integrate_weights_near(const Image& envmap, const artifacts::LightSet& lights,
                                          const std::vector<double>& angles_deg,
                                          const IntegrateOptions& options, int grid,
                                          const artifacts::CellMap* base_cells = nullptr);

/// Reference path: each rotation resamples the map (math::rotate_latlong_y) and integrates it
/// over the fixed cells. Same result as integrate_weights up to interpolation.
artifacts::Weights weights_rotating_map(const Image& envmap, const artifacts::LightSet& lights,
                                        const std::vector<double>& angles_deg,
                                        const IntegrateOptions& options);

/// Reads the integration params every stage that integrates shares: kind (point |
/// gaussian_pixel | gaussian_angular), variance, sigma_deg and intensities (divide | multiply |
/// ignore), with their defaults and ranges; the caller reads the rest and calls finish().
IntegrateOptions read_integrate_options(ParamReader& p);

/// Stage `integrate`. Inputs: "lights" (directions.json), "cells" (cells.rla), "envmap"
/// (working-resolution envmap.exr). Params: kind (point | gaussian_pixel | gaussian_angular),
/// variance (px^2), sigma_deg (degrees), intensities (divide | multiply | ignore),
/// rotations_deg (list of degrees, default [0]), near_grid (anchors per side for near lights,
/// default 4). Outputs: weights.rla, weights.json.
void run_integrate(const StageIO& io);

}  // namespace relight::stages
