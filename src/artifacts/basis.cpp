#include "artifacts/basis.h"

#include <cmath>

#include "base/error.h"
#include "base/files.h"

namespace relight::artifacts {

nlohmann::json basis_to_json(const math::LightBasis& basis) {
  nlohmann::json j;
  j["model"] = math::basis_model_name(basis.model);
  j["name"] = basis.name();
  j["terms"] = basis.terms();
  if (basis.model == math::BasisModel::hsh) j["order"] = basis.order;
  if (basis.model == math::BasisModel::rbf) {
    j["sigma_rad"] = basis.sigma;
    j["centres"] = nlohmann::json::array();
    for (const auto& c : basis.centres) j["centres"].push_back({c.x, c.y, c.z});
  }
  return j;
}

math::LightBasis basis_from_json(const nlohmann::json& j, const std::string& source) {
  math::LightBasis b;
  const auto model = j.contains("model") && j["model"].is_string()
                         ? math::basis_model_from_name(j["model"].get<std::string>())
                         : std::nullopt;
  if (!model) fail("{}: 'model' must be one of lambertian, ptm, hsh, rbf", source);
  b.model = *model;
  if (b.model == math::BasisModel::hsh) {
    if (!j.contains("order") || !j["order"].is_number_integer() || j["order"].get<int>() < 1 ||
        j["order"].get<int>() > 3)
      fail("{}: an hsh basis needs 'order' 1, 2 or 3", source);
    b.order = j["order"].get<int>();
  }
  if (b.model == math::BasisModel::rbf) {
    if (!j.contains("sigma_rad") || !j["sigma_rad"].is_number() ||
        !(j["sigma_rad"].get<double>() > 0) || !j.contains("centres") || !j["centres"].is_array() ||
        j["centres"].empty())
      fail("{}: an rbf basis needs a positive 'sigma_rad' and its 'centres'", source);
    b.sigma = j["sigma_rad"].get<double>();
    for (const auto& c : j["centres"]) {
      if (!c.is_array() || c.size() != 3 || !c[0].is_number() || !c[1].is_number() ||
          !c[2].is_number())
        fail("{}: 'centres' must hold [x, y, z] directions", source);
      b.centres.push_back({c[0].get<double>(), c[1].get<double>(), c[2].get<double>()});
    }
  }
  return b;
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  try {
    return nlohmann::json::parse(read_file_text(path));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not JSON ({})", path.string(), e.what());
  }
}

}  // namespace relight::artifacts
