#pragma once
/// A ray's first hit on an axis-aligned box (the slab method, robust to rays parallel to a
/// face). World units; any frame, as long as the ray and the box share it.
#include <optional>

#include "math/vec.h"

namespace relight::math {

/// An axis-aligned box: the closed set min <= x <= max on every axis (min <= max).
struct Box {
  Vec3 min;
  Vec3 max;
};

/// The smallest t >= 0 with origin + t direction in `box` (the box is closed: a ray that only
/// grazes an edge or a face hits it), or nullopt when the ray misses. An origin inside the
/// box gives 0. A direction component of 0 (a ray parallel to a pair of faces) hits only when
/// the origin lies between those faces. `direction` need not be unit (t is in its units);
/// the zero vector hits only from inside. Never NaN for finite input.
std::optional<double> ray_box_entry(const Vec3& origin, const Vec3& direction, const Box& box);

}  // namespace relight::math
