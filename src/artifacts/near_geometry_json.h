#pragma once
/// The JSON form of a near-light geometry (math/near_light.h), as directions.json, the
/// weights' anchors and the light_directions stage's params hold it (world units):
///   {"view_width": w, "centre": [cx, cy], "plane": {"point": [x, y, z], "normal": [x, y, z]}}
/// or, with a bounding box instead of the plane,
///   {"view_width": w, "centre": [cx, cy], "box": {"min": [x, y, z], "max": [x, y, z]}}
#include <nlohmann/json.hpp>
#include <string>

#include "math/near_light.h"

namespace relight::artifacts {

/// The JSON form of `g` (file comment): "plane" or "box", never both.
nlohmann::json near_geometry_to_json(const math::NearGeometry& g);

/// Reads the JSON form. "centre", "plane" and the plane's "point" and "normal" may be left out
/// (their defaults: [0, 0], z = 0, normal +z); a "box" needs both "min" and "max". Throws
/// UserError "<source>: <field>.<key> ..." when a value is missing or of the wrong shape, when
/// both plane and box are given, or when math::near_geometry_problem refuses the geometry.
math::NearGeometry near_geometry_from_json(const nlohmann::json& j, const std::string& source,
                                           const std::string& field);

}  // namespace relight::artifacts
