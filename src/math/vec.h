#pragma once
/// A tiny 3-vector of doubles for directions on the sphere (world frame: right-handed, y up,
/// camera at +z looking along -z; see DESIGN.md "Conventions").
#include <cmath>

namespace relight::math {

/// A 3-vector (x, y, z) in double precision. Plain value type; no invariant.
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// Component-wise sum.
constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
/// Component-wise difference.
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
/// Negation.
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
/// Scaling by a scalar.
constexpr Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
/// Scaling by a scalar.
constexpr Vec3 operator*(Vec3 a, double s) { return s * a; }
/// Dot product.
constexpr double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
/// Cross product (right-handed).
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// Euclidean length.
inline double length(Vec3 a) { return std::sqrt(dot(a, a)); }
/// `a` scaled to unit length; the zero vector is returned unchanged (callers that can meet it
/// must test for it first).
inline Vec3 normalize(Vec3 a) {
  const double l = length(a);
  return l > 0.0 ? (1.0 / l) * a : a;
}

}  // namespace relight::math
