#include "stages/light_directions.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "artifacts/near_geometry_json.h"
#include "base/error.h"
#include "base/files.h"
#include "io/number_table.h"
#include "stages/params.h"

namespace relight::stages {

using artifacts::LightSet;
using artifacts::write_light_set;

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

math::NearLights near_lights_from(std::string_view text, const std::string& source,
                                  const nlohmann::json& geometry, std::optional<int> expected_count) {
  math::NearLights near;
  for (const auto& nl : strip_count(number_lines(text, source), source, false)) {
    if (nl.values.size() != 3)
      fail("{}:{}: expected three numbers 'x y z' (a light's position), found {}", source, nl.line,
           nl.values.size());
    near.positions.push_back({nl.values[0], nl.values[1], nl.values[2]});
  }
  if (near.positions.empty()) fail("{}: no light positions", source);
  if (expected_count && static_cast<int>(near.positions.size()) != *expected_count)
    fail("{}: expected {} light positions (one per image), found {}", source, *expected_count,
         near.positions.size());
  near.geometry = artifacts::near_geometry_from_json(geometry, "light_directions", "geometry");
  const std::string why = math::near_reference(near);
  if (!why.empty()) fail("{}: {}", source, why);
  return near;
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
    {.name = "geometry",
     .type = ParamType::object,
     .doc = "Near lights: the file holds positions; where the pixels lie (light_stage.geometry)."},
};
}  // namespace

RELIGHT_STAGE_KIND(light_directions) = {"light_directions",     1,
                                        kLightDirectionsInputs, kLightDirectionsOutputs,
                                        kLightDirectionsParams, run_light_directions};

void run_light_directions(const StageIO& io) {
  ParamReader p(relight_stage_kind_light_directions, io.params);
  auto convention = direction_convention_from_name(p.choice("convention"), "light_directions");
  std::optional<int> count;
  if (p.has("count")) count = p.integer("count");
  const nlohmann::json geometry = p.has("geometry") ? p.raw("geometry") : nlohmann::json();
  p.finish();
  const auto& dir_path = io.input("directions");
  LightSet lights;
  if (geometry.is_null()) {
    lights.directions =
        parse_light_directions(read_file_text(dir_path), dir_path.string(), convention, count);
  } else {
    lights.near = near_lights_from(read_file_text(dir_path), dir_path.string(), geometry, count);
    lights.directions = lights.near->reference_directions;
  }
  const int n = static_cast<int>(lights.directions.size());
  if (!io.input_list("intensities").empty()) {
    const auto& int_path = io.input("intensities");
    lights.intensities = parse_light_intensities(read_file_text(int_path), int_path.string(), n);
  } else {
    lights.intensities.assign(lights.directions.size(), {1.0, 1.0, 1.0});
  }
  write_light_set(io.output("directions.json"), lights);
}

}  // namespace relight::stages
