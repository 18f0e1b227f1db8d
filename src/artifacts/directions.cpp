#include "artifacts/directions.h"

#include <algorithm>
#include <cmath>

#include "artifacts/near_geometry_json.h"
#include "base/error.h"
#include "base/files.h"

namespace relight::artifacts {
namespace {

/// The file's JSON; throws UserError naming it when it is not JSON.
nlohmann::json parse_json_file(const std::filesystem::path& path) {
  try {
    return nlohmann::json::parse(read_file_text(path));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not valid JSON: {}", path.string(), e.what());
  }
}

}  // namespace

nlohmann::json light_set_to_json(const LightSet& lights) {
  nlohmann::json j;
  j["directions"] = nlohmann::json::array();
  for (const auto& d : lights.directions) j["directions"].push_back({d.x, d.y, d.z});
  j["intensities"] = nlohmann::json::array();
  for (const auto& i : lights.intensities) j["intensities"].push_back({i[0], i[1], i[2]});
  nlohmann::json skipped = nlohmann::json::array();
  for (std::size_t i = 0; i < lights.skipped.size(); ++i)
    if (lights.skipped[i]) skipped.push_back(i);
  if (!skipped.empty()) j["skipped"] = skipped;
  if (lights.near) {
    const math::NearLights& n = *lights.near;
    nlohmann::json near;
    near["positions"] = nlohmann::json::array();
    for (const auto& q : n.positions) near["positions"].push_back({q.x, q.y, q.z});
    near["geometry"] = near_geometry_to_json(n.geometry);
    j["near"] = near;
  }
  return j;
}

LightSet light_set_from_json(const nlohmann::json& j, const std::string& source) {
  LightSet out;
  auto triple = [&](const nlohmann::json& v, const char* what, std::size_t index) {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
      fail("{}: {}[{}] must be three numbers, found {}", source, what, index, v.dump());
    return std::array<double, 3>{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  };
  if (!j.is_object() || !j.contains("directions") || !j["directions"].is_array() ||
      !j.contains("intensities") || !j["intensities"].is_array())
    fail("{}: expected an object with 'directions' and 'intensities' lists", source);
  for (std::size_t i = 0; i < j["directions"].size(); ++i) {
    auto a = triple(j["directions"][i], "directions", i);
    math::Vec3 d{a[0], a[1], a[2]};
    if (std::abs(math::length(d) - 1.0) > 1e-6)
      fail("{}: directions[{}] must be a unit vector, found length {}", source, i, math::length(d));
    out.directions.push_back(d);
  }
  for (std::size_t i = 0; i < j["intensities"].size(); ++i) {
    auto a = triple(j["intensities"][i], "intensities", i);
    for (double v : a)
      if (!(v > 0.0)) fail("{}: intensities[{}] must be > 0, found {}", source, i, v);
    out.intensities.push_back(a);
  }
  if (out.directions.size() != out.intensities.size())
    fail("{}: {} directions but {} intensities", source, out.directions.size(),
         out.intensities.size());
  if (out.directions.empty()) fail("{}: no lights", source);
  if (j.contains("skipped")) {
    const auto& sk = j["skipped"];
    if (!sk.is_array()) fail("{}: 'skipped' must be a list of light indices", source);
    out.skipped.assign(out.directions.size(), false);
    for (const auto& v : sk) {
      if (!v.is_number_unsigned() || v.get<std::size_t>() >= out.directions.size())
        fail("{}: 'skipped' must hold light indices in [0, {}), found {}", source,
             out.directions.size(), v.dump());
      out.skipped[v.get<std::size_t>()] = true;
    }
    if (std::find(out.skipped.begin(), out.skipped.end(), false) == out.skipped.end())
      fail("{}: every light is skipped", source);
  }
  if (j.contains("near")) {
    const nlohmann::json& n = j["near"];
    if (!n.is_object() || !n.contains("positions") || !n["positions"].is_array() ||
        !n.contains("geometry") || !n["geometry"].is_object())
      fail("{}: near must be an object with 'positions' and 'geometry'", source);
    math::NearLights near;
    for (std::size_t i = 0; i < n["positions"].size(); ++i) {
      auto a = triple(n["positions"][i], "near.positions", i);
      near.positions.push_back({a[0], a[1], a[2]});
    }
    if (near.positions.size() != out.directions.size())
      fail("{}: {} near.positions for {} lights", source, near.positions.size(),
           out.directions.size());
    near.geometry = near_geometry_from_json(n["geometry"], source, "near.geometry");
    const std::string why = math::near_reference(near);
    if (!why.empty()) fail("{}: near: {}", source, why);
    out.near = std::move(near);
  }
  return out;
}

LightSet read_light_set(const std::filesystem::path& path) {
  return light_set_from_json(parse_json_file(path), path.string());
}

void write_light_set(const std::filesystem::path& path, const LightSet& lights, int indent,
                     bool final_newline) {
  write_file_atomic(path, light_set_to_json(lights).dump(indent) + (final_newline ? "\n" : ""));
}

LightRecord light_record_from_json(const nlohmann::json& j, const std::string& source) {
  const auto& d = j.is_object() && j.contains("direction") ? j["direction"] : nlohmann::json();
  if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number() ||
      !d[2].is_number() || !j.contains("confidence") || !j["confidence"].is_number() ||
      !j.contains("condition") || !j["condition"].is_string())
    fail("{}: expected a light.json with condition, direction [x, y, z] and confidence", source);
  LightRecord r;
  r.direction = {d[0].get<double>(), d[1].get<double>(), d[2].get<double>()};
  if (!(std::abs(math::length(r.direction) - 1.0) < 1e-6))
    fail("{}: direction must be a unit vector, found length {}", source, math::length(r.direction));
  r.condition = j["condition"].get<std::string>();
  r.source = j.value("source", "");
  r.confidence = j["confidence"].get<double>();
  r.json = j;
  return r;
}

LightRecord read_light_record(const std::filesystem::path& path) {
  return light_record_from_json(parse_json_file(path), path.string());
}

void write_light_record(const std::filesystem::path& path, const nlohmann::json& record) {
  light_record_from_json(record, path.string());
  write_file_atomic(path, record.dump(1));
}

}  // namespace relight::artifacts
