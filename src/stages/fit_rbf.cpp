// Stage `fit_rbf`: radial basis interpolation over the light directions (math/rbf.h), one
// angular Gaussian per light, fitted through every pixel's samples with the ridge of
// math/ridge.h. Inputs "stack" (+ "pixels"), "lights". Outputs coefficients.rla (N planes)
// and basis.json (with the centres and width).
#include <cmath>

#include "artifacts/directions.h"
#include "math/rbf.h"
#include "math/sphere.h"
#include "stages/basis_fit.h"
#include "stages/basis_params.h"
#include "stages/params.h"

namespace relight::stages {

namespace {
constexpr ParamDecl kParams[] = {kBasisLambdaParam, kBasisSigmaParam, kBasisSkipParam};

void run(const StageIO& io);
}  // namespace

RELIGHT_STAGE_KIND(fit_rbf) = {"fit_rbf", 1, kFitInputs, kFitOutputs, kParams, run};

namespace {
void run(const StageIO& io) {
  ParamReader p(relight_stage_kind_fit_rbf, io.params);
  const double lambda = p.number("lambda");
  const double sigma_deg = p.number("rbf_sigma_deg");
  const bool skip = p.boolean("skip_degenerate");
  p.finish();
  math::LightBasis basis;
  basis.model = math::BasisModel::rbf;
  basis.centres = artifacts::read_light_set(io.input("lights")).directions;
  basis.sigma =
      sigma_deg > 0 ? sigma_deg * math::kPi / 180.0 : math::rbf_default_sigma(basis.centres);
  run_basis_fit(io, "fit_rbf", basis, lambda, skip);
}
}  // namespace

}  // namespace relight::stages
