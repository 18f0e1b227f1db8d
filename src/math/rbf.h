#pragma once
/// Radial basis interpolation over light directions (as in cnr-isti-vclab/relight's RBF):
/// one angular Gaussian per sampled light i,
///   phi_i(l) = exp((l . l_i - 1) / sigma^2),
/// so a pixel's reflectance function is sum_i c_i phi_i(l), fitted through the N samples
/// (with the ridge of math/ridge.h). Far from every light the functions decay to 0: an RBF
/// never extrapolates light where nothing was sampled.
#include <vector>

#include "math/vec.h"

namespace relight::math {

/// The RBF terms of direction `l`: one per centre, width `sigma` radians (> 0).
void rbf_eval(const std::vector<Vec3>& centres, double sigma, Vec3 l, double* out);

/// The default width: the mean over the lights of the angle to the nearest other light
/// (radians; pi / 4 for fewer than 2 lights, and never below 1 degree).
double rbf_default_sigma(const std::vector<Vec3>& lights);

}  // namespace relight::math
