#pragma once
/// Env-map lighting projected onto a fitted lighting basis (thesis 4.2.4 with a fitted
/// reflectance function in place of the sampled one): for every rotation a of the map
/// (L_a(theta, phi) = L(theta, phi - a), DESIGN "Conventions", as `integrate` rotates it),
///   W_a[j][c] = sum over map pixels w of L_c(w) dOmega(w) g(w') b_j(w~'),  w' = rotate_y(w, a)
/// (the solid-angle-weighted integral of the rotated map against basis term j), so a pixel
/// with coefficients c_j relights as sum_j W_a[j] c_j: a (rotations x J) x (J x pixels)
/// product.
///
/// Directions the capture did not sample. r = the largest angle from any light to its nearest
/// other light (the capture's sampling radius; pi / 2 for one light). A direction within r of
/// some light is used as it is. Beyond r:
///  - outside = nearest: it is taken by the nearest sampled light (w~' = that light's
///    direction, g = 1), as Voronoi relighting takes every direction: no energy is lost and
///    nothing is extrapolated;
///  - outside = fade: g falls linearly from 1 at r to 0 at 2 r (w~' = w'), so light from where
///    nothing was sampled is dropped.
/// Lambertian bases are projected onto their relighting form (lambertian.h): the irradiance
/// E_a(n) = sum L dOmega g max(0, n . w~') is computed at 256 normals and fitted by the 9
/// quadratic monomials (ridge 1e-6), plus the ambient's sum L dOmega g.
#include <array>
#include <vector>

#include "math/image.h"
#include "math/light_basis.h"

namespace relight::math {

enum class OutsideLight { nearest, fade };

/// The projection of one rotation: weights[j * 3 + c], and the Voronoi path's normaliser
/// alpha = max_c sum_w L_c dOmega / I_{nearest light, c} (what max_channel_sum divides by).
struct ProjectedLight {
  std::vector<double> weights;
  double alpha = 0.0;
};

/// Projects `envmap` (3 channels, linear) rotated by each of `angles_rad` onto `basis`
/// (terms(): J, or kLambertianRelightTerms for lambertian) given the sampled `lights` and
/// their per-channel intensities (for alpha).
std::vector<ProjectedLight> project_envmap(const Image& envmap,
                                           const std::vector<double>& angles_rad,
                                           const LightBasis& basis, const std::vector<Vec3>& lights,
                                           const std::vector<std::array<double, 3>>& intensities,
                                           OutsideLight outside);

/// The capture's sampling radius r of the file comment (radians).
double sampling_radius(const std::vector<Vec3>& lights);

}  // namespace relight::math
