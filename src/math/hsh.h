#pragma once
/// Hemispherical harmonics (Gautron et al. 2004), the orthonormal basis of the hemisphere
/// facing the camera (+z): with theta the angle from +z and phi = atan2(y, x),
///   H_l^m = sqrt(2) K_l^m cos(m phi) P_l^m(2 cos theta - 1)      m > 0
///   H_l^0 = K_l^0 P_l^0(2 cos theta - 1)
///   H_l^m = sqrt(2) K_l^m sin(-m phi) P_l^-m(2 cos theta - 1)    m < 0
/// K_l^m = sqrt((2l + 1) (l - |m|)! / (2 pi (l + |m|)!)), P_l^m the associated Legendre
/// functions. Order n uses l = 0 .. n: (n + 1)^2 terms (4, 9, 16 for orders 1, 2, 3), listed
/// l by l, m = -l .. l. Directions behind the hemisphere (z < 0) are evaluated at the horizon
/// (cos theta clamped to 0): the basis is not defined there and must not extrapolate.
#include "math/vec.h"

namespace relight::math {

/// Terms of order `order` (>= 0): (order + 1)^2.
constexpr int hsh_terms(int order) { return (order + 1) * (order + 1); }

/// The hsh_terms(order) values of direction `l` (unit), order <= 6 (asserted).
void hsh_eval(int order, Vec3 l, double* out);

}  // namespace relight::math
