#pragma once
/// The light-direction artifacts.
///
/// directions.json, the light set (written by `light_directions`, `find_lights` and
/// `collect_directions`; read by `voronoi`, `integrate`, `evaluate`, `simulate` and the report):
///   {"directions": [[x, y, z], ...], "intensities": [[r, g, b], ...]}
/// one entry per light (per image of the stack, in light order). A direction is a unit vector
/// from the object toward the light in the world frame (DESIGN "Conventions": y up, the camera
/// at +z looking along -z). An intensity is the light's relative radiance per channel R, G, B
/// (unitless, > 0; all 1 when the capture gives none). Optional "skipped": [i, ...], the lights
/// whose pictures are not used (a free-form highlight too uncertain, on_uncertain: skip): they
/// keep their place (the stack still holds their pictures) but own no Voronoi cell, so their
/// weight is 0. Absent when none is skipped.
///
/// Near lights (a light stage given by `positions`, math/near_light.h) add
///   "near": {"positions": [[x, y, z], ...], "geometry": {"view_width": w, "centre": [cx, cy],
///            "plane": {"point": [x, y, z], "normal": [x, y, z]}}}
/// (world units); "directions" then hold the reference directions (from the surface point at
/// the image centre) and "intensities" the irradiance there. Far-light sets have no "near".
///
/// light.json, one condition's light (written by `highlight_direction`, read by
/// `collect_directions`): a JSON object with at least "condition" (the condition id),
/// "direction" ([x, y, z], unit, object toward the light, as above) and "confidence" (in
/// [0, 1]); usually also "source" (detected | manual direction | manual ball pixel),
/// "theta_deg" / "phi_deg" (the direction's spherical angles, degrees), "ball_pixel" ([x, y],
/// image pixels, integer = pixel centre) and the detector's diagnostics, kept as written.
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "math/near_light.h"
#include "math/vec.h"

namespace relight::artifacts {

/// The artifact the `light_directions` stage writes (directions.json): unit directions and
/// per-channel intensities (all 1 when the capture gives none), one per image.
struct LightSet {
  std::vector<math::Vec3> directions;
  std::vector<std::array<double, 3>> intensities;
  /// Per light: true when its picture is skipped (see above); empty when none is.
  std::vector<bool> skipped;
  bool is_skipped(std::size_t i) const { return i < skipped.size() && skipped[i]; }
  /// Near lights: positions and geometry (reference_* filled); empty for distant lights.
  std::optional<math::NearLights> near;
};

/// JSON form {"directions": [[x,y,z],...], "intensities": [[r,g,b],...]}.
nlohmann::json light_set_to_json(const LightSet& lights);
/// Reads the JSON form; throws UserError naming `source` when it is malformed, the two lists
/// differ in length, a direction is not unit length (to 1e-6), an intensity is not > 0, or
/// "skipped" is not a list of light indices leaving at least one light.
LightSet light_set_from_json(const nlohmann::json& j, const std::string& source);
/// Reads a directions.json file (see light_set_from_json). Throws UserError naming the file
/// when it is missing, not JSON (a damaged or short file) or not a light set.
LightSet read_light_set(const std::filesystem::path& path);
/// Writes `lights` as directions.json at `path` (atomic): light_set_to_json(lights) indented
/// by `indent` spaces, with a final newline when `final_newline`. Throws UserError naming the
/// file on an I/O failure.
void write_light_set(const std::filesystem::path& path, const LightSet& lights, int indent = 1,
                     bool final_newline = false);

/// One condition's light as light.json holds it.
struct LightRecord {
  std::string condition;          ///< the condition id
  std::string source;             ///< "detected", "manual direction", ...; "" when absent
  math::Vec3 direction{0, 0, 1};  ///< unit, from the object toward the light (world frame)
  double confidence = 0;          ///< of the direction, in [0, 1]
  nlohmann::json json;            ///< the whole object, every field as written
};

/// Reads a light.json object; throws UserError naming `source` when it lacks a string
/// "condition", a "direction" of three numbers or a number "confidence", or when the direction
/// is not unit length (to 1e-6).
LightRecord light_record_from_json(const nlohmann::json& j, const std::string& source);
/// Reads a light.json file (see light_record_from_json); throws UserError naming the file when
/// it is missing or not JSON (a damaged or short file).
LightRecord read_light_record(const std::filesystem::path& path);
/// Checks `record` as light_record_from_json does (throws UserError naming `path`) and writes
/// it as light.json at `path` (atomic, indent 1).
void write_light_record(const std::filesystem::path& path, const nlohmann::json& record);

}  // namespace relight::artifacts
