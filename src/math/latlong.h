#pragma once
/// Latitude-longitude (equirectangular) environment maps, as DESIGN.md "Conventions" fixes
/// them: a W x H map (W = 2H usually, not required), pixel (i, j) (column i from the left, row
/// j from the top) has its centre at continuous coordinates u = i + 0.5, v = j + 0.5, and
///   phi = 2 pi u / W - pi  (centre column +z, left and right edges -z),
///   theta = pi v / H       (top row up, +y).
/// Values are linear radiance; maps are relight::Image (1, 3 or 4 channels; every channel is
/// treated alike). Sums over a map are always weighted by solid angle (thesis section 3.2).
#include <vector>

#include "math/image.h"
#include "math/sphere.h"

namespace relight::math {

/// Continuous lat-long coordinates: u in [0, W) (columns), v in [0, H] (rows), pixel units.
struct LatLongCoord {
  double u = 0.0;
  double v = 0.0;
};

/// Integer pixel of a lat-long map: column i in [0, W), row j in [0, H).
struct LatLongPixel {
  int i = 0;
  int j = 0;
};

/// Direction at continuous coordinates (u, v) of a W x H map (u, v in pixels; any u wraps,
/// v outside [0, H] is clamped to the poles).
Vec3 direction_from_latlong_coord(LatLongCoord c, int width, int height);

/// Continuous coordinates of direction `d` (need not be unit) in a W x H map: u in [0, W)
/// (phi = +pi, the -z seam, maps to u = 0, i.e. the left edge), v in [0, H]; (0, +1, 0) gives
/// v = 0 and (0, -1, 0) gives v = H.
LatLongCoord latlong_coord_from_direction(Vec3 d, int width, int height);

/// Direction through the centre of pixel (i, j) of a W x H map.
Vec3 latlong_pixel_direction(int i, int j, int width, int height);

/// The pixel containing direction `d`: column wrapped into [0, W), row clamped into [0, H)
/// (so +y lands in row 0 and -y in row H-1, and the -z seam in column 0).
LatLongPixel latlong_pixel_from_direction(Vec3 d, int width, int height);

/// Exact solid angle (steradians) of any pixel in row j of a W x H map:
/// (cos theta_j0 - cos theta_j1) 2 pi / W with theta_j0 = pi j / H, theta_j1 = pi (j+1) / H.
/// It equals the DESIGN formula sin(theta_c)(2 pi / W)(pi / H) times the per-map constant
/// sin(pi / 2H) / (pi / 2H), so it keeps the mandatory sin theta weighting while the whole map
/// sums to exactly 4 pi at any size. This is the one the project uses.
double latlong_pixel_solid_angle(int j, int width, int height);

/// The midpoint-rule solid angle sin(theta_c)(2 pi / W)(pi / H) of a pixel in row j (DESIGN's
/// formula). Its sum over a map is 4 pi (1 + (pi / 2H)^2 / 6 + ...): 4e-4 high at 64 x 32.
double latlong_pixel_solid_angle_midpoint(int j, int width, int height);

/// latlong_pixel_solid_angle for every row j in [0, H) (H values, steradians).
std::vector<double> latlong_row_solid_angles(int width, int height);

/// Integrated energy per channel: sum over pixels of value * exact solid angle (radiance x sr).
/// Returns `map.channels` values; an empty map gives zeros.
std::vector<double> latlong_energy(const Image& map);

/// Bilinear lookup of `map` in direction `d` (need not be unit), between pixel centres,
/// wrapping around in phi (column -1 is column W-1) and clamping in theta (rows beyond the
/// first/last centre take the first/last row). Writes map.channels floats to `out`.
/// The map must not be empty (asserted).
void sample_latlong(const Image& map, Vec3 d, float* out);

/// Bilinear lookup at continuous coordinates (u, v) with the same wrap/clamp rules.
void sample_latlong_at(const Image& map, LatLongCoord c, float* out);

/// The map rotated about y by `angle` radians (any value, negative too):
/// L_a(theta, phi) = L(theta, phi - a), i.e. the content moves toward larger phi (to the
/// right) by a W / (2 pi) pixels, with circular linear interpolation between columns for
/// fractional shifts. Integer pixel shifts are exact; every row's sum, hence the integrated
/// energy, is preserved exactly up to rounding for any angle.
Image rotate_latlong_y(const Image& map, double angle);

/// The map resampled to width x height, preserving integrated energy per channel.
/// Along each axis that shrinks (or keeps its size) it is an area-weighted box filter: each
/// target pixel is the solid-angle-weighted mean of the source area it covers (exact
/// overlaps, so non-integer ratios are right); along an axis that grows it is linear
/// interpolation between pixel centres (wrapping in phi, clamped in theta); the result is then
/// rescaled per channel so its energy equals the source's (channels whose energy is not positive
/// are left as they are). Attributes are copied. Width and height must be >= 1 (asserted; callers
/// validate user input).
Image resample_latlong(const Image& map, int width, int height);

}  // namespace relight::math
