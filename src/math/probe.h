#pragma once
/// Light probes <-> lat-long maps (thesis 5.3.4), with DESIGN.md "Conventions": the probe is
/// seen by an orthographic camera at +z looking along -z; image x is right, image y is down
/// (top row first), the probe's unit-disk coordinates (a, b) are a right, b up.
///  - Mirror ball: point (a, b) has normal n = (a, b, sqrt(1 - a^2 - b^2)) and shows the
///    direction r = 2 (n.v) n - v with v = (0, 0, 1). Centre: +z; rim: -z.
///  - Angular map (Debevec's probe format): point (u, v), rho = sqrt(u^2 + v^2), shows
///    d = (u / rho sin(pi rho), v / rho sin(pi rho), cos(pi rho)). Centre: +z; rim: -z.
/// Pixels outside the unit disk are never read (Debevec's probes carry a caption there).
/// Output lat-long maps are W x W/2 (see latlong.h), same channel count as the input.
#include <optional>

#include "math/image.h"
#include "math/latlong.h"
#include "math/vec.h"

namespace relight::math {

/// A circle in image pixel coordinates: pixel (x, y) covers [x, x+1) x [y, y+1), so the
/// centre of a W x H image is (W / 2, H / 2) and the largest centred circle has r = min/2.
struct Circle {
  double cx = 0.0;
  double cy = 0.0;
  double r = 0.0;
};

/// A point in the probe's unit disk: a right, b up (a^2 + b^2 <= 1 inside).
struct DiskPoint {
  double a = 0.0;
  double b = 0.0;
};

/// The largest circle centred in a width x height image (r = min(width, height) / 2).
Circle centred_circle(int width, int height);

/// True when `circle` is finite, has r > 0 and lies inside the width x height image, allowing
/// it to overhang each edge by at most half a pixel (lookups clamp to the edge pixels; tools
/// that put pixel centres at integer coordinates, like pfstools, place a full-frame ball's
/// centre half a pixel off ours).
bool circle_inside_image(const Circle& circle, int width, int height);

/// Direction shown by mirror-ball disk point p (a^2 + b^2 <= 1; points outside are projected
/// onto the rim). Unit vector.
Vec3 ball_direction(DiskPoint p);

/// Disk point of the mirror ball that shows direction `d` (need not be unit): the normal is
/// the half vector n = normalize(d + v), (a, b) = (n.x, n.y). Exactly -z has no unique point;
/// it has the whole rim; (0, 1) is returned.
DiskPoint ball_point_from_direction(Vec3 d);

/// Direction shown by angular-map disk point p (rho <= 1; rho > 1 is clamped to the rim).
Vec3 angular_direction(DiskPoint p);

/// Angular-map disk point showing direction `d` (need not be unit): rho = acos(z) / pi,
/// (a, b) = rho (x, y) / |(x, y)|; +z gives the centre, -z the rim point (0, 1).
DiskPoint angular_point_from_direction(Vec3 d);

/// Image pixel coordinates (continuous, x right, y down) of disk point p in `circle`.
/// x = cx + a r, y = cy - b r.
inline void image_coord_from_disk(const Circle& circle, DiskPoint p, double& x, double& y) {
  x = circle.cx + p.a * circle.r;
  y = circle.cy - p.b * circle.r;
}

/// Disk point of continuous image coordinates (x, y) in `circle`.
inline DiskPoint disk_from_image_coord(const Circle& circle, double x, double y) {
  return {(x - circle.cx) / circle.r, (circle.cy - y) / circle.r};
}

/// Unwraps a mirror-ball image (the ball fills `circle`, pixels) into a width x width/2
/// lat-long map: each map pixel looks up the ball at the point showing its centre direction,
/// bilinearly, using only image pixels whose centres lie inside the disk (weights
/// renormalised over those). Requires width >= 2 and a circle inside the image (asserted;
/// the CLI validates user input first). Directions near -z come from the rim, where the ball
/// compresses them: expect blur there.
Image latlong_from_ball(const Image& ball, const Circle& circle, int width);

/// Renders a lat-long map as a size x size mirror-ball image whose disk fills the image
/// (circle = centred_circle(size, size)); pixels outside the disk are 0. size >= 1.
Image ball_from_latlong(const Image& map, int size);

/// Unwraps an angular map (Debevec's probe format) that fills `circle` into a width x width/2
/// lat-long map; as latlong_from_ball, pixels outside the disk are ignored.
Image latlong_from_angular(const Image& angular, const Circle& circle, int width);

/// Renders a lat-long map as a size x size angular map (disk fills the image, outside 0).
Image angular_from_latlong(const Image& map, int size);

}  // namespace relight::math
