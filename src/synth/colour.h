#pragma once
/// Small vector helpers the renderer needs beyond math/vec.h: component access, colour
/// products and the mirror reflection. Header-only, no state.
#include <algorithm>

#include "math/vec.h"

namespace relight::synth {

/// Component c (0 = x/r, 1 = y/g, 2 = z/b) of `v`.
constexpr double comp(const math::Vec3& v, int c) { return c == 0 ? v.x : (c == 1 ? v.y : v.z); }

/// Component-wise product (colour times colour).
constexpr math::Vec3 hadamard(const math::Vec3& a, const math::Vec3& b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}

/// Largest component.
constexpr double max_component(const math::Vec3& v) { return std::max({v.x, v.y, v.z}); }

/// Mirror reflection of `wo` (unit, pointing away from the surface) about the unit normal `n`:
/// r = 2 (n.wo) n - wo.
constexpr math::Vec3 reflect(const math::Vec3& wo, const math::Vec3& n) {
  return (2.0 * math::dot(n, wo)) * n - wo;
}

/// The direction toward the orthographic camera (DESIGN: camera at +z looking along -z).
inline constexpr math::Vec3 kViewDirection{0.0, 0.0, 1.0};

}  // namespace relight::synth
