#include "stages/light_directions.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "base/error.h"
#include "base/files.h"
#include "io/number_table.h"
#include "stages/params.h"

namespace relight::stages {
namespace {

// The table grammar lives in io, where the manifest check reads it too.
using io::number_lines;
using io::strip_count;

}  // namespace

DirectionConvention direction_convention_from_name(std::string_view name, std::string_view where) {
  if (name == "from_object") return DirectionConvention::from_object;
  if (name == "toward_object") return DirectionConvention::toward_object;
  fail("{}: convention must be 'from_object' or 'toward_object', found '{}'", where, name);
}

std::vector<math::Vec3> parse_light_directions(std::string_view text, const std::string& source,
                                               DirectionConvention convention,
                                               std::optional<int> expected_count) {
  auto lines = strip_count(number_lines(text, source), source, false);
  std::vector<math::Vec3> dirs;
  dirs.reserve(lines.size());
  for (const auto& nl : lines) {
    if (nl.values.size() != 3)
      fail("{}:{}: expected three numbers 'x y z', found {}", source, nl.line, nl.values.size());
    math::Vec3 d{nl.values[0], nl.values[1], nl.values[2]};
    double len = math::length(d);
    if (!(len > 1e-12))
      fail("{}:{}: light {} has the zero vector as its direction; expected a non-zero vector",
           source, nl.line, dirs.size());
    d = (convention == DirectionConvention::toward_object ? -1.0 : 1.0) / len * d;
    dirs.push_back(d);
  }
  if (expected_count && static_cast<int>(dirs.size()) != *expected_count)
    fail("{}: expected {} light directions (one per image), found {}", source, *expected_count,
         dirs.size());
  return dirs;
}

std::vector<std::array<double, 3>> parse_light_intensities(std::string_view text,
                                                           const std::string& source,
                                                           int expected_count) {
  auto lines = strip_count(number_lines(text, source), source, true,
                           static_cast<std::size_t>(std::max(expected_count, 0)));
  std::vector<std::array<double, 3>> out;
  for (const auto& nl : lines) {
    std::array<double, 3> rgb{};
    if (nl.values.size() == 1) {
      rgb = {nl.values[0], nl.values[0], nl.values[0]};
    } else if (nl.values.size() == 3) {
      rgb = {nl.values[0], nl.values[1], nl.values[2]};
    } else {
      fail("{}:{}: expected 'r g b' or one grey value, found {} numbers", source, nl.line,
           nl.values.size());
    }
    for (double v : rgb)
      if (!(v > 0.0)) fail("{}:{}: light intensities must be > 0, found {}", source, nl.line, v);
    out.push_back(rgb);
  }
  if (static_cast<int>(out.size()) != expected_count)
    fail("{}: expected {} light intensities (one per image), found {}", source, expected_count,
         out.size());
  return out;
}

nlohmann::json light_set_to_json(const LightSet& lights) {
  nlohmann::json j;
  j["directions"] = nlohmann::json::array();
  for (const auto& d : lights.directions) j["directions"].push_back({d.x, d.y, d.z});
  j["intensities"] = nlohmann::json::array();
  for (const auto& i : lights.intensities) j["intensities"].push_back({i[0], i[1], i[2]});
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
  return out;
}

LightSet read_light_set(const std::filesystem::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(path));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not valid JSON: {}", path.string(), e.what());
  }
  return light_set_from_json(j, path.string());
}

void run_light_directions(const StageIO& io) {
  ParamReader p("light_directions", io.params);
  auto convention = direction_convention_from_name(
      p.choice("convention", "from_object", {"from_object", "toward_object"}), "light_directions");
  std::optional<int> count;
  if (p.has("count")) count = p.integer_in("count", 1, 1, 1 << 20);
  p.finish();
  const auto& dir_path = io.input("directions");
  LightSet lights;
  lights.directions =
      parse_light_directions(read_file_text(dir_path), dir_path.string(), convention, count);
  const int n = static_cast<int>(lights.directions.size());
  if (!io.input_list("intensities").empty()) {
    const auto& int_path = io.input("intensities");
    lights.intensities = parse_light_intensities(read_file_text(int_path), int_path.string(), n);
  } else {
    lights.intensities.assign(lights.directions.size(), {1.0, 1.0, 1.0});
  }
  write_file_atomic(io.output("directions.json"), light_set_to_json(lights).dump(1));
}

namespace {
constexpr SlotDecl kLightDirectionsInputs[] = {
    {"directions", Arity::one, ArtifactType::capture_file},
    {"intensities", Arity::optional, ArtifactType::capture_file},
};
constexpr OutputDecl kLightDirectionsOutputs[] = {
    {"directions", "directions.json", ArtifactType::directions},
};
constexpr ParamDecl kLightDirectionsParams[] = {
    {.name = "convention",
     .type = ParamType::choice,
     .default_json = R"("from_object")",
     .choices = "from_object|toward_object",
     .doc = "Whether the file's vectors point from the object to the light."},
    {.name = "count",
     .type = ParamType::integer,
     .lo = 1,
     .hi = 1 << 20,
     .doc = "Number of images the directions must match (planner)."},
};
}  // namespace

RELIGHT_STAGE_KIND(light_directions) = {"light_directions",     1,
                                        kLightDirectionsInputs, kLightDirectionsOutputs,
                                        kLightDirectionsParams, run_light_directions};

}  // namespace relight::stages
