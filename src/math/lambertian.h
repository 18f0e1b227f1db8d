#pragma once
/// The per-pixel Lambertian model with an ambient term: I(l) = max(0, a . l) + b, a = albedo
/// times the normal, b the ambient (interreflected, unmodelled) light. Fitted by least
/// squares on the linear terms (x, y, z, 1) of the light direction, WITHOUT the darkest and
/// brightest samples of the pixel (attached shadows break the linear model where a . l < 0,
/// highlights where the surface is not matte): the samples are ordered by their channel sum,
/// floor(drop_dark N) darkest and floor(drop_bright N) brightest are left out (fewer when
/// fewer than 4 would remain), with the ridge of math/ridge.h on the normal equations.
#include <vector>

#include "math/vec.h"

namespace relight::math {

inline constexpr int kLambertianTerms = 4;  ///< a_x, a_y, a_z, b per channel
/// The quadratic monomials of a unit normal (nz^2 = 1 - nx^2 - ny^2 is left out: it is not
/// independent of the others on the sphere).
inline constexpr int kQuadraticMonomials = 9;
/// Terms of the relighting form (lambertian_relight_terms): the quadratic monomials of the
/// normal times the albedo, and the ambient.
inline constexpr int kLambertianRelightTerms = kQuadraticMonomials + 1;

struct LambertianFitOptions {
  double drop_dark = 0.25;
  double drop_bright = 0.1;
  double lambda = 1e-3;  ///< relative ridge (math/ridge.h)
  /// Extra ridge on the ambient b: ambient_ridge times the kept samples' count. Lights in a
  /// narrow cone (z nearly constant) cannot tell a_z from b; this keeps the light in a.
  double ambient_ridge = 1.0;
};

/// The linear terms (x, y, z, 1) of direction `l`.
void lambertian_terms(Vec3 l, double* out);

/// Fits one pixel: `y` holds N x 3 values (light-major, RGB, the lights' intensities divided
/// out), `dirs` the N unit directions. Writes coeffs[t * 3 + c] for term t of
/// lambertian_terms and channel c. `order` is scratch. Never writes NaN for finite input: a
/// singular system (every kept light in one direction) falls back to the ambient-only fit
/// (a = 0, b = the kept samples' mean). Needs N >= 1 (asserted).
void fit_lambertian_pixel(const std::vector<Vec3>& dirs, const float* y,
                          const LambertianFitOptions& options, double* coeffs,
                          std::vector<int>& order);

/// The model's value max(0, a . l) + b for one channel (coeffs as fit_lambertian_pixel's,
/// channel c).
double lambertian_value(const double* coeffs, int c, Vec3 l);

/// The relighting form of one channel's coefficients (a, b): with rho = |a|, n = a / rho,
/// out = rho (nx^2, ny^2, nx ny, nx nz, ny nz, nx, ny, nz, 1) and out[9] = b. The
/// irradiance of any lighting, E(n) = integral L(w) max(0, n . w) dw, is approximated by a
/// quadratic form in (n, 1) (Ramamoorthi and Hanrahan 2001: accurate to a few percent), so
/// relit = sum_m q_m out_m + b integral L: linear in these terms.
void lambertian_relight_terms(double ax, double ay, double az, double b, double* out);

/// The 9 quadratic monomials of unit normal `n` in the order of lambertian_relight_terms.
void quadratic_monomials(Vec3 n, double* out);

}  // namespace relight::math
