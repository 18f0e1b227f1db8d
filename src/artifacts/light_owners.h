#pragma once
/// The light-owners artifact: which office-room condition each light of a light set belongs to
/// (find_lights finds one or several lights per condition), written by `find_lights` beside its
/// directions.json, read by `lighting_basis` (cells grouped by condition) and the report.
///
/// On disk: lights.json, {"method": text, "condition": [per light: the owning condition's index
/// in [0, C)], "ids": [per condition: its id], "share": [per light: the fraction of its
/// condition's sampled energy it holds, in [0, 1]; 1 for a single light]}. "condition" and
/// "share" have one entry per light of the directions.json, in the same order.
#include <filesystem>
#include <string>
#include <vector>

namespace relight::artifacts {

/// The owners of the lights of one light set.
struct LightOwners {
  std::string method;            ///< how find_lights found them (manual, importance, ...)
  std::vector<int> condition;    ///< per light: index of the owning condition, >= 0
  std::vector<std::string> ids;  ///< per condition: its id
  std::vector<double> share;     ///< per light: its share of the condition's energy
};

/// Writes `owners` as lights.json at `path` (atomic, indent 2, final newline). Throws
/// UserError naming the file on an I/O failure.
void write_light_owners(const std::filesystem::path& path, const LightOwners& owners);

/// Reads a lights.json file. Throws UserError naming the file when it is missing, not JSON (a
/// damaged or short file), or when "condition" is not a list of condition indices >= 0;
/// "method", "ids" and "share" are optional (empty when absent) but must have their types.
LightOwners read_light_owners(const std::filesystem::path& path);

}  // namespace relight::artifacts
