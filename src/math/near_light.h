#pragma once
/// Near lights: point lights given by position instead of direction (issue 18 item 4).
///
/// The model, stated once (DESIGN axes: y up, orthographic camera at +z looking along -z):
///  - Object space. The image of W x H pixels covers a world rectangle `view_width` wide
///    (square pixels, s = view_width / W) centred on (centre_x, centre_y). Pixel (i, j) (top row
///    j = 0, centre at i + 0.5, j + 0.5) sees the ray x = cx + (i + 0.5 - W/2) s,
///    y = cy + (H/2 - j - 0.5) s, travelling along -z (synth's OrthoCamera agrees). The
///    object's surface is approximated by ONE plane through `point` with normal `normal`
///    (normal.z != 0: not seen edge-on); the ray meets it at
///    z = point.z - (n.x (x - point.x) + n.y (y - point.y)) / n.z. That is the pixel's
///    position x_p. The size of the stack does not matter (a half-size stack has s twice as
///    large), so geometry is given in world units, never in pixels.
///  - Or a bounding box instead of the plane (NearGeometry::box, object-space axis-aligned):
///    x_p is the ray's first hit on the box (for a ray along -z: its top face z = max.z
///    wherever min.x <= x <= max.x and min.y <= y <= max.y, edges included); a ray that
///    misses the box falls back to the plane through the box centre facing the camera
///    (z = (min.z + max.z) / 2).
///  - The reference point x_ref is the surface point at the image centre; light i's
///    reference direction is d_i = (L_i - x_ref) / |L_i - x_ref| and its reference distance
///    r_i = |L_i - x_ref|. A capture's intensities are the lights' irradiance at x_ref.
///  - At pixel p, light i comes from d_i(p) = (L_i - x_p) / |L_i - x_p| with irradiance
///    gain_i(p) = (r_i / |L_i - x_p|)^2 relative to x_ref (isotropic point lights, inverse
///    square law). So a sample divided by its intensity and by gain_i(p) is the pixel's
///    reflectance under unit irradiance from d_i(p): what the far-light code expects.
///  - Extremes: a distance below kMinDistanceFraction r_i (a pixel at the light) is clamped to
///    it, so the gain is at most kMinDistanceFraction^-2 and never infinite; where L_i = x_p
///    exactly the direction is the reference direction d_i. A light in the plane gives a
///    tangent direction (n . d = 0) and a finite gain. No NaN for finite input.
#include <optional>
#include <string>
#include <vector>

#include "math/ray_box.h"
#include "math/vec.h"

namespace relight::math {

/// Distances are clamped at this fraction of the light's reference distance.
inline constexpr double kMinDistanceFraction = 1e-6;

/// Where the pixels lie in object space (file comment).
struct NearGeometry {
  double view_width = 0.0;  ///< world units covered by the image's width, > 0
  double centre_x = 0.0;    ///< world x of the image centre
  double centre_y = 0.0;    ///< world y of the image centre
  Vec3 point{0.0, 0.0, 0.0};
  Vec3 normal{0.0, 0.0, 1.0};  ///< unit, normal.z != 0
  /// When set, the box replaces the plane (point and normal are unused).
  std::optional<Box> box;
};

/// "" when `g` is usable, else why not (view_width <= 0 or not finite, a normal of length 0
/// or parallel to the image plane, a box whose min is not below its max on every axis, a
/// non-finite value).
std::string near_geometry_problem(const NearGeometry& g);

/// The position x_p of the centre of pixel (i, j) of a width x height image (file comment).
Vec3 surface_point(const NearGeometry& g, int width, int height, double i, double j);

/// The point of the plane at world (x, y) (the ray along -z through it meets the plane there).
Vec3 plane_point(const NearGeometry& g, double x, double y);

/// The object point the ray along -z through world (x, y) gives: plane_point, or with a box
/// its first hit on the box, else the plane through the box centre facing the camera.
Vec3 object_point(const NearGeometry& g, double x, double y);

/// The reference point x_ref: the surface point at the image centre (object_point).
Vec3 reference_point(const NearGeometry& g);

/// One light seen from one surface point.
struct NearSample {
  Vec3 direction;     ///< unit, from the point toward the light
  double gain = 1.0;  ///< irradiance relative to the reference point, (r_ref / r)^2
};

/// Light at `light` (world position) seen from `x`, with reference distance `reference_distance`
/// (> 0) and reference direction `fallback` (used when x is exactly at the light).
NearSample near_sample(const Vec3& light, double reference_distance, const Vec3& fallback,
                       const Vec3& x);

/// The lights of a near-light capture: positions (world units) and the geometry; the
/// reference directions and distances follow from them (near_reference).
struct NearLights {
  std::vector<Vec3> positions;
  NearGeometry geometry;
  std::vector<Vec3> reference_directions;    ///< d_i, unit
  std::vector<double> reference_distances;   ///< r_i > 0
};

/// Fills reference_directions and reference_distances from positions and geometry. Returns ""
/// or why it cannot (a light at the reference point, naming it by its 0-based index).
std::string near_reference(NearLights& near);

/// Directions and gains of every light at pixel (i, j) of a width x height image
/// (dirs and gains are resized to the light count).
void near_samples_at_pixel(const NearLights& near, int width, int height, int i, int j,
                           std::vector<Vec3>& dirs, std::vector<double>& gains);

}  // namespace relight::math
