#include "math/light_basis.h"

#include <fmt/format.h>

#include "math/hsh.h"
#include "math/lambertian.h"
#include "math/ptm.h"
#include "math/rbf.h"

namespace relight::math {

int LightBasis::terms() const {
  switch (model) {
    case BasisModel::lambertian:
      return kLambertianTerms;
    case BasisModel::ptm:
      return kPtmTerms;
    case BasisModel::hsh:
      return hsh_terms(order);
    case BasisModel::rbf:
      return static_cast<int>(centres.size());
  }
  return 0;
}

void LightBasis::eval(Vec3 l, double* out) const {
  switch (model) {
    case BasisModel::lambertian:
      return lambertian_terms(l, out);
    case BasisModel::ptm:
      return ptm_terms(l, out);
    case BasisModel::hsh:
      return hsh_eval(order, l, out);
    case BasisModel::rbf:
      return rbf_eval(centres, sigma, l, out);
  }
}

std::string LightBasis::name() const {
  if (model == BasisModel::hsh) return fmt::format("hsh{}", order);
  return basis_model_name(model);
}

std::optional<BasisModel> basis_model_from_name(const std::string& name) {
  if (name == "lambertian") return BasisModel::lambertian;
  if (name == "ptm") return BasisModel::ptm;
  if (name == "hsh") return BasisModel::hsh;
  if (name == "rbf") return BasisModel::rbf;
  return std::nullopt;
}

const char* basis_model_name(BasisModel model) {
  switch (model) {
    case BasisModel::lambertian:
      return "lambertian";
    case BasisModel::ptm:
      return "ptm";
    case BasisModel::hsh:
      return "hsh";
    case BasisModel::rbf:
      return "rbf";
  }
  return "?";
}

}  // namespace relight::math
