// Stage `fit_lambertian`: the Lambertian model with an ambient term (math/lambertian.h) of
// every pixel and channel, fitted without each pixel's darkest and brightest samples.
// Inputs "stack" (+ "pixels"), "lights". Outputs coefficients.rla (4 planes: a_x, a_y, a_z,
// b) and basis.json.
#include "stages/basis_fit.h"
#include "stages/basis_params.h"
#include "stages/params.h"

namespace relight::stages {

namespace {
constexpr ParamDecl kParams[] = {kBasisLambdaParam, kBasisDropDarkParam, kBasisDropBrightParam,
                                 kBasisSkipParam};

void run(const StageIO& io);
}  // namespace

RELIGHT_STAGE_KIND(fit_lambertian) = {"fit_lambertian", 1, kFitInputs, kFitOutputs, kParams, run};

namespace {
void run(const StageIO& io) {
  ParamReader p(relight_stage_kind_fit_lambertian, io.params);
  math::LambertianFitOptions o;
  o.lambda = p.number("lambda");
  o.drop_dark = p.number("drop_dark");
  o.drop_bright = p.number("drop_bright");
  const bool skip = p.boolean("skip_degenerate");
  p.finish();
  math::LightBasis basis;
  basis.model = math::BasisModel::lambertian;
  run_basis_fit(io, "fit_lambertian", basis, o.lambda, skip, o);
}
}  // namespace

}  // namespace relight::stages
