#pragma once
/// Directions on the unit sphere and their spherical angles, exactly as DESIGN.md
/// "Conventions" fixes them (thesis eq. 3.2, section 4.2.1):
///   d(theta, phi) = (sin theta sin phi, cos theta, sin theta cos phi),
///   theta in [0, pi] measured from +y (up), phi = atan2(x, z) in (-pi, pi], phi = 0 is +z
///   (toward the camera), phi = +pi/2 is +x.
/// Directions point from the object toward the light. Angles are radians.
#include <vector>

#include "math/vec.h"

namespace relight::math {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kFourPi = 4.0 * kPi;

/// Polar angle theta (from +y, [0, pi]) and azimuth phi (atan2(x, z), (-pi, pi]), radians.
struct SphericalAngles {
  double theta = 0.0;
  double phi = 0.0;
};

/// Unit direction for (theta, phi) in radians (any real values; no failure).
Vec3 direction_from_angles(double theta, double phi);
/// Unit direction for `angles`.
inline Vec3 direction_from_angles(SphericalAngles angles) {
  return direction_from_angles(angles.theta, angles.phi);
}

/// Spherical angles of direction `d` (need not be unit length). theta = acos(y / |d|) in
/// [0, pi]; phi = atan2(x, z) in [-pi, pi] (the seam: -z gives +pi, or -pi for x = -0.0);
/// at the poles (x = z = 0) phi is 0. The zero vector gives theta = pi/2, phi = 0 (never NaN).
SphericalAngles angles_from_direction(Vec3 d);

/// Rotation of a direction about +y by `angle` radians, in the sense that increases phi:
/// angles_from_direction(rotate_y(d, a)).phi == phi(d) + a (mod 2 pi). This is the rotation
/// the env-map rotation L_a(theta, phi) = L(theta, phi - a) applies to the lighting.
Vec3 rotate_y(Vec3 d, double angle);

/// Angle between two directions in radians ([0, pi]); robust near 0 and pi (atan2 form).
double angle_between(Vec3 a, Vec3 b);

/// For each direction, the angle (radians) to the nearest other one; pi for a lone direction.
std::vector<double> nearest_neighbour_angles(const std::vector<Vec3>& directions);

}  // namespace relight::math
