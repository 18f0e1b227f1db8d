#include "math/sphere.h"

#include <algorithm>
#include <cmath>

namespace relight::math {

Vec3 direction_from_angles(double theta, double phi) {
  const double st = std::sin(theta);
  return {st * std::sin(phi), std::cos(theta), st * std::cos(phi)};
}

SphericalAngles angles_from_direction(Vec3 d) {
  const double horizontal = std::hypot(d.x, d.z);
  if (horizontal == 0.0) {
    // The poles (and the zero vector): phi is undefined, so it is pinned to 0 instead of the
    // +-pi that atan2(+-0, -0) would give.
    if (d.y == 0.0) return {kPi / 2.0, 0.0};
    return {d.y > 0.0 ? 0.0 : kPi, 0.0};
  }
  // atan2 form of acos(y / |d|): accurate near the poles and needs no normalisation.
  return {std::atan2(horizontal, d.y), std::atan2(d.x, d.z)};
}

Vec3 rotate_y(Vec3 d, double angle) {
  // phi = atan2(x, z): rotating (z, x) by +angle in that plane increases phi by angle.
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {d.x * c + d.z * s, d.y, d.z * c - d.x * s};
}

double angle_between(Vec3 a, Vec3 b) { return std::atan2(length(cross(a, b)), dot(a, b)); }

std::vector<double> nearest_neighbour_angles(const std::vector<Vec3>& directions) {
  std::vector<double> out(directions.size(), kPi);
  for (std::size_t i = 0; i < directions.size(); ++i)
    for (std::size_t j = 0; j < directions.size(); ++j)
      if (j != i) out[i] = std::min(out[i], angle_between(directions[i], directions[j]));
  return out;
}

}  // namespace relight::math
