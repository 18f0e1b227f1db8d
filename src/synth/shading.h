#pragma once
/// Shading of a ray-cast scene (raster.h) under directional lights and lat-long env maps.
///
/// Reflectance model (radiance toward the camera, v = +z, for unit normal n, incident unit
/// direction wi from the surface toward the light, mirror direction r = 2 (n.v) n - v):
///   L_o = kd / pi * Int L(wi) max(0, n.wi) dw
///       + ks * Int_{n.wi > 0} L(wi) P_e(r.wi) dw,   P_e(c) = (e + 1) / (2 pi) max(0, c)^e.
/// P_e is a normalised Phong lobe on the sphere of directions around r: it integrates to 1
/// over the hemisphere around r, so the specular albedo is exactly ks wherever the lobe lies
/// above the surface's horizon, and less near grazing angles where the horizon cuts it (no
/// energy is ever created). As a BRDF it is f = kd / pi + ks P_e(r.wi) / (n.wi).
/// A directional light of irradiance E (W/m^2 on a surface facing it) from wi gives
///   L_o = kd / pi * max(0, n.wi) E + ks [n.wi > 0] P_e(r.wi) E.
/// Env maps are integrated over their pixels with exact solid angles (math/latlong.h).
#include <string>
#include <vector>

#include "math/image.h"
#include "synth/raster.h"

namespace relight::synth {

/// The normalised Phong lobe P_e(c) = (e + 1) / (2 pi) max(0, c)^e, per steradian.
double phong_lobe(double exponent, double cos_r);

/// The cosine to the mirror direction below which the env integrals skip the lobe of
/// `exponent` (its value is below 1e-7 of the peak there); 0 for exponent 0.
double lobe_threshold(double exponent);

/// Radiance image of `surface` lit by one directional light from unit direction `wi` (toward
/// the light) with irradiance `irradiance` (RGB). Pixels that miss get `background`.
Image shade_directional(const SurfaceBuffer& surface, const math::Vec3& wi, const Rgb& irradiance,
                        const Rgb& background);

/// Radiance image of `surface` (of `scene`, for the pixels' world positions) lit by an
/// isotropic point light at world `position` whose irradiance at distance `reference_distance`
/// (on a surface facing it) is `irradiance`: at a surface point x the light comes from
/// (position - x) / r with irradiance irradiance (reference_distance / r)^2, r = |position - x|
/// (near lights, math/near_light.h; r is clamped at 1e-6 reference_distance).
Image shade_point(const Scene& scene, const SurfaceBuffer& surface, const math::Vec3& position,
                  double reference_distance, const Rgb& irradiance, const Rgb& background);

/// Throws UserError starting with `name` unless `map` is a 3-channel image of at least 2x1
/// pixels whose values are all finite and non-negative (naming the first bad pixel).
void check_envmap(const Image& map, const std::string& name);

/// An env map prepared for integration: the directions of its non-zero pixels (rotated about
/// y by `rotation`, DESIGN's sense) and their radiance times solid angle.
class EnvLighting {
 public:
  /// Prepares `latlong` (3 channels, W x H lat-long, linear radiance) rotated by `rotation`
  /// radians. Rotating the directions is exact (no resampling). Throws UserError starting with
  /// `name` when the map has not 3 channels, is smaller than 2x1, or holds a negative or
  /// non-finite value (naming the pixel).
  EnvLighting(const Image& latlong, double rotation, const std::string& name);

  /// Number of directions kept (pixels with any non-zero channel).
  int count() const { return static_cast<int>(radiance_sa_.size() / 3); }
  /// Directions as a 3 x count row-major matrix (x row, y row, z row).
  const std::vector<float>& directions_t() const { return directions_t_; }
  /// Radiance x solid angle, count x 3 row-major (W/m^2 per direction, RGB).
  const std::vector<float>& radiance_sa() const { return radiance_sa_; }

 private:
  std::vector<float> directions_t_;
  std::vector<float> radiance_sa_;
};

/// For m unit normals (m x 3 floats) seen from v = +z, computes the irradiance
/// Int L max(0, n.wi) dw (m x 3, into `irradiance`) and, for each exponent e in `exponents`,
/// the specular integral Int_{n.wi>0} L P_e(r.wi) dw (m x 3, into specular[l]). The cosines
/// are GEMMs (OpenBLAS); lobe values below 1e-7 of the lobe's peak are skipped.
void integrate_normals(const EnvLighting& env, const float* normals, std::size_t m,
                       const std::vector<double>& exponents, std::vector<float>& irradiance,
                       std::vector<std::vector<float>>& specular);

/// How shade_env evaluates the integrals.
enum class EnvMethod {
  exact,  ///< integrate_normals on every pixel's own normal (the brute-force reference)
  grid,   ///< integrate on a grid of normals over the visible hemisphere and interpolate
};

/// Options of shade_env.
struct EnvShadeOptions {
  EnvMethod method = EnvMethod::grid;
  /// Grid nodes per side for EnvMethod::grid (>= 8). The grid is equal-angle: node (u, v) in
  /// [-1, 1]^2 is the normal at angle |(u, v)| * 90 degrees from +z toward (u, v).
  int grid_size = 128;
  Rgb background{0.0, 0.0, 0.0};  ///< radiance of pixels that miss every object
};

/// Radiance image of `surface` lit by `env` (3 channels, linear).
Image shade_env(const SurfaceBuffer& surface, const EnvLighting& env,
                const EnvShadeOptions& options = {});

}  // namespace relight::synth
