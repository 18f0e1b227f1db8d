// Stage `fit_hsh`: hemispherical harmonics of order 1 to 3 (math/hsh.h) for every pixel and
// channel, least squares with the ridge of math/ridge.h. Inputs "stack" (+ "pixels"),
// "lights". Outputs coefficients.rla ((order + 1)^2 planes) and basis.json.
#include "stages/basis_fit.h"
#include "stages/basis_params.h"
#include "stages/params.h"

namespace relight::stages {

namespace {
constexpr ParamDecl kParams[] = {kBasisLambdaParam, kBasisOrderParam, kBasisSkipParam};

void run(const StageIO& io);
}  // namespace

RELIGHT_STAGE_KIND(fit_hsh) = {"fit_hsh", 1, kFitInputs, kFitOutputs, kParams, run};

namespace {
void run(const StageIO& io) {
  ParamReader p(relight_stage_kind_fit_hsh, io.params);
  const double lambda = p.number("lambda");
  math::LightBasis basis;
  basis.model = math::BasisModel::hsh;
  basis.order = p.integer("order");
  const bool skip = p.boolean("skip_degenerate");
  p.finish();
  run_basis_fit(io, "fit_hsh", basis, lambda, skip);
}
}  // namespace

}  // namespace relight::stages
