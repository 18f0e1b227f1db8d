#pragma once
/// What the fit stages (fit_lambertian, fit_ptm, fit_hsh, fit_rbf) share: reading a pixel's
/// samples out of the stack, the fits themselves, and the run function that writes the
/// coefficient planes (artifacts/basis.h). Each stage kind lives in its own file and only
/// declares its params and builds its basis.
#include <string>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "math/lambertian.h"
#include "math/light_basis.h"
#include "stages/stage.h"

namespace relight::stages {

/// The inputs and outputs every fit stage declares.
inline constexpr SlotDecl kFitInputs[] = {
    {"stack", Arity::one, ArtifactType::stack},
    {"pixels", Arity::optional, ArtifactType::pixel_list},
    {"lights", Arity::one, ArtifactType::directions},
};
inline constexpr OutputDecl kFitOutputs[] = {
    {"coefficients", "coefficients.rla", ArtifactType::stack},
    {"basis", "basis.json", ArtifactType::table},
};

/// The samples of stored pixels [p0, p0 + count) of `stack`: out[(q * N + i) * 3 + c] is
/// pixel p0 + q under light i, channel c, divided by the light's intensity.
void gather_samples(const artifacts::StackView& stack, const artifacts::LightSet& lights,
                    std::size_t p0, std::size_t count, float* out);

/// Fits the linear basis `basis` (not lambertian) to every pixel: c = P y with the ridge
/// pseudo-inverse P of the lights' design matrix (math/ridge.h, relative ridge `lambda`),
/// computed as one tiled (J x N) x (N x pixels) product per colour plane (relight_frames).
/// Returns the coefficient planes (a stack of J terms, the input's pixels and precision).
/// Throws UserError naming `what` when the lights do not determine the basis.
artifacts::Stack fit_linear_basis(const artifacts::StackView& stack,
                                  const artifacts::LightSet& lights, const math::LightBasis& basis,
                                  double lambda, const std::string& what);

/// fit_linear_basis for near lights (lights.near, math/near_light.h; fit_linear_basis calls it
/// for them): each pixel's own ridge pseudo-inverse of the design at its light directions,
/// applied to its samples divided by the lights' inverse-square gains there. A pixel whose
/// directions do not determine the basis uses the reference directions' pseudo-inverse. Cost
/// per pixel N J^2 + J^3 (rbf: J = N).
artifacts::Stack fit_linear_basis_near(const artifacts::StackView& stack,
                                       const artifacts::LightSet& lights,
                                       const math::LightBasis& basis, double lambda,
                                       const std::string& what);

/// Fits the robust Lambertian model (math/lambertian.h) to every pixel (near lights: with each
/// pixel's own directions and the gains divided out, as fit_linear_basis_near).
artifacts::Stack fit_lambertian_basis(const artifacts::StackView& stack,
                                      const artifacts::LightSet& lights,
                                      const math::LambertianFitOptions& options);

/// The Lambertian relighting form (math/lambertian.h) of coefficient planes a_x, a_y, a_z, b
/// (fit_lambertian_basis's): kLambertianRelightTerms planes in float, the same pixels.
artifacts::Stack lambertian_relight_planes(const artifacts::StackView& coefficients);

/// A clear error (or, with skip, the reason) when `basis` cannot be fitted from `lights`;
/// "" when it can.
std::string basis_degeneracy(const math::LightBasis& basis, const artifacts::LightSet& lights);

/// The shared body of the fit stages: maps "stack" (+ "pixels") and "lights", fits `basis`
/// (lambertian with `lambertian`), writes coefficients.rla and basis.json. When the lights
/// cannot determine the basis: with `skip_degenerate` basis.json records why (no
/// coefficients), else UserError "<kind>: <why>; choose a model with fewer terms
/// (stages.basis.kind)".
void run_basis_fit(const StageIO& io, const std::string& kind, math::LightBasis basis,
                   double lambda, bool skip_degenerate,
                   const math::LambertianFitOptions& lambertian = {});

}  // namespace relight::stages
