// Stage `fit_ptm`: the biquadratic polynomial texture map (math/ptm.h) of every pixel and
// channel, least squares with the ridge of math/ridge.h. Inputs "stack" (+ "pixels"),
// "lights". Outputs coefficients.rla (6 planes) and basis.json (artifacts/basis.h).
#include "stages/basis_fit.h"
#include "stages/basis_params.h"
#include "stages/params.h"

namespace relight::stages {

namespace {
constexpr ParamDecl kParams[] = {kBasisLambdaParam, kBasisSkipParam};

void run(const StageIO& io);
}  // namespace

RELIGHT_STAGE_KIND(fit_ptm) = {"fit_ptm", 1, kFitInputs, kFitOutputs, kParams, run};

namespace {
void run(const StageIO& io) {
  ParamReader p(relight_stage_kind_fit_ptm, io.params);
  const double lambda = p.number("lambda");
  const bool skip = p.boolean("skip_degenerate");
  p.finish();
  math::LightBasis basis;
  basis.model = math::BasisModel::ptm;
  run_basis_fit(io, "fit_ptm", basis, lambda, skip);
}
}  // namespace

}  // namespace relight::stages
