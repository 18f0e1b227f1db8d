#pragma once
/// Light-stage light directions and intensities (thesis 4.1, 4.2.1). The project's convention
/// is a unit vector from the object toward the light (DESIGN "Conventions"); files written the
/// other way round (from the light toward the object, like Debevec's light stage 6 file) are
/// read with DirectionConvention::toward_object and negated.
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "artifacts/directions.h"
#include "math/vec.h"
#include "stages/stage.h"

namespace relight::stages {

/// Which way the vectors of a directions file point.
enum class DirectionConvention {
  from_object,    ///< from the object toward the light (ours; the UW photometric-stereo files)
  toward_object,  ///< from the light toward the object (Debevec's light stage 6 file)
};

/// Parses "from_object" / "toward_object"; throws UserError naming `where` otherwise.
DirectionConvention direction_convention_from_name(std::string_view name, std::string_view where);

/// Light directions read from a text file: one light per line, three numbers "x y z"
/// (spaces, tabs or commas between them); blank lines and lines starting with '#' are skipped;
/// an optional first line holding a single integer is the light count and must match the
/// number of lines that follow. Each vector is normalised and, for toward_object, negated, so
/// the result is always unit vectors from the object toward the light (world frame, y up).
/// `source` names the file in messages. When `expected_count` is given (the number of images)
/// the count must match. Throws UserError naming the file and line for a line that is not
/// three finite numbers, a zero vector, a count mismatch, or an empty file.
std::vector<math::Vec3> parse_light_directions(std::string_view text, const std::string& source,
                                               DirectionConvention convention,
                                               std::optional<int> expected_count = std::nullopt);

/// Light intensities (relative radiance of each light, per RGB channel) from a text file in
/// the same line format: "r g b" or a single grey value per line, optional count line first.
/// Throws UserError naming the file and line for a malformed line, a value <= 0 or non-finite,
/// or a count different from `expected_count`.
std::vector<std::array<double, 3>> parse_light_intensities(std::string_view text,
                                                           const std::string& source,
                                                           int expected_count);

/// Near lights (math/near_light.h): positions read from a text file in the same line format
/// ("x y z" per light, world units, optional count line) and the geometry as JSON
/// ({view_width, centre: [x, y], plane: {point, normal}}, light_stage.geometry), with the
/// reference directions and distances filled. Throws UserError naming the file (and line)
/// for a malformed line, a count mismatch, an unusable geometry or a light at the reference
/// point.
math::NearLights near_lights_from(std::string_view text, const std::string& source,
                                  const nlohmann::json& geometry,
                                  std::optional<int> expected_count = std::nullopt);

/// Stage `light_directions`. Inputs: "directions" (text file), optional "intensities" (text
/// file). Params: convention (from_object | toward_object, default from_object), count (number
/// of images, optional), geometry (near lights: the directions file holds positions, see
/// near_lights_from). Output: directions.json (with "near" for near lights).
void run_light_directions(const StageIO& io);

}  // namespace relight::stages
