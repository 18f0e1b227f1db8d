#pragma once
/// Polynomial texture maps (Malzbender et al. 2001): the biquadratic in the light's projection
/// onto the image plane, (lu, lv) = (x, y) of the unit light direction (+z toward the camera):
///   I(l) = c0 lu^2 + c1 lv^2 + c2 lu lv + c3 lu + c4 lv + c5.
#include "math/vec.h"

namespace relight::math {

inline constexpr int kPtmTerms = 6;

/// The six PTM terms of direction `l` (unit) in the order of the file comment.
void ptm_terms(Vec3 l, double* out);

}  // namespace relight::math
