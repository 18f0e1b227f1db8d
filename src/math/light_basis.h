#pragma once
/// The fitted lighting bases as one value type: which model, its order / centres / width,
/// the number of terms J and their values at a light direction. Each model's functions live
/// in their own file (lambertian.h, ptm.h, hsh.h, rbf.h); this file only dispatches.
#include <optional>
#include <string>
#include <vector>

#include "math/vec.h"

namespace relight::math {

enum class BasisModel { lambertian, ptm, hsh, rbf };

/// A basis over light directions.
struct LightBasis {
  BasisModel model = BasisModel::ptm;
  int order = 2;              ///< hsh: 1 .. 3
  std::vector<Vec3> centres;  ///< rbf: one per sampled light
  double sigma = 0.0;         ///< rbf: width, radians (> 0)

  /// Number of fitted terms J per channel.
  int terms() const;
  /// The J term values at unit direction `l` (lambertian: the linear terms x, y, z, 1).
  void eval(Vec3 l, double* out) const;
  /// "lambertian", "ptm", "hsh2", "rbf": the candidate's name in reports.
  std::string name() const;
};

/// "lambertian" | "ptm" | "hsh" | "rbf" -> the model; nullopt otherwise.
std::optional<BasisModel> basis_model_from_name(const std::string& name);
/// The model's name as basis_model_from_name takes it.
const char* basis_model_name(BasisModel model);

}  // namespace relight::math
