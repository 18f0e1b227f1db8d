#include "artifacts/near_geometry_json.h"

#include "base/error.h"

namespace relight::artifacts {

namespace {
nlohmann::json vec_json(const math::Vec3& v) { return {v.x, v.y, v.z}; }
}  // namespace

nlohmann::json near_geometry_to_json(const math::NearGeometry& g) {
  nlohmann::json j = {{"view_width", g.view_width}, {"centre", {g.centre_x, g.centre_y}}};
  if (g.box)
    j["box"] = {{"min", vec_json(g.box->min)}, {"max", vec_json(g.box->max)}};
  else
    j["plane"] = {{"point", vec_json(g.point)}, {"normal", vec_json(g.normal)}};
  return j;
}

math::NearGeometry near_geometry_from_json(const nlohmann::json& j, const std::string& source,
                                           const std::string& field) {
  if (!j.is_object())
    fail("{}: {} must be an object {{view_width, centre, plane or box}}, found {}", source, field,
         j.dump());
  auto numbers = [&](const nlohmann::json& v, std::size_t n, const std::string& key) {
    if (!v.is_array() || v.size() != n)
      fail("{}: {}.{} must be a list of {} numbers, found {}", source, field, key, n, v.dump());
    std::vector<double> out;
    for (const auto& x : v) {
      if (!x.is_number())
        fail("{}: {}.{} must be a list of {} numbers, found {}", source, field, key, n, v.dump());
      out.push_back(x.get<double>());
    }
    return out;
  };
  auto vec = [&](const nlohmann::json& v, const std::string& key) {
    const auto a = numbers(v, 3, key);
    return math::Vec3{a[0], a[1], a[2]};
  };
  math::NearGeometry g;
  if (!j.contains("view_width") || !j["view_width"].is_number())
    fail("{}: {}.view_width must be a number, found {}", source, field,
         j.contains("view_width") ? j["view_width"].dump() : std::string("none"));
  g.view_width = j["view_width"].get<double>();
  if (j.contains("centre")) {
    const auto c = numbers(j["centre"], 2, "centre");
    g.centre_x = c[0];
    g.centre_y = c[1];
  }
  if (j.contains("plane") && j.contains("box"))
    fail("{}: {} holds both 'plane' and 'box'; give one", source, field);
  if (j.contains("plane")) {
    const nlohmann::json& pl = j["plane"];
    if (!pl.is_object()) fail("{}: {}.plane must be an object {{point, normal}}", source, field);
    if (pl.contains("point")) g.point = vec(pl["point"], "plane.point");
    if (pl.contains("normal")) g.normal = math::normalize(vec(pl["normal"], "plane.normal"));
  }
  if (j.contains("box")) {
    const nlohmann::json& b = j["box"];
    if (!b.is_object() || !b.contains("min") || !b.contains("max"))
      fail("{}: {}.box must be an object {{min: [x, y, z], max: [x, y, z]}}", source, field);
    g.box = math::Box{vec(b["min"], "box.min"), vec(b["max"], "box.max")};
  }
  const std::string why = math::near_geometry_problem(g);
  if (!why.empty()) fail("{}: {}: {}", source, field, why);
  return g;
}

}  // namespace relight::artifacts
