#pragma once
/// The truth-record artifact of a synthetic capture: truth/<kind>.json (light_stage.json,
/// office_room.json, free_form.json), written by synth beside the analytic scene, read by the
/// `truth` stage and by `bench tradeoff`.
///
/// On disk: a JSON object (keys in the writer's order, indent 2, final newline). The one field
/// a reader uses is "linear_scale": the capture's linear image value per unit of the analytic
/// scene's radiance (unitless ratio, finite and > 0), so truth frames = scene radiance x
/// linear_scale are in the relit frames' units. The other fields (kind, lights, conditions,
/// notes) describe the capture for people and are kept as written.
#include <filesystem>
#include <nlohmann/json.hpp>

namespace relight::artifacts {

/// Writes `record` at `path` (atomic, indent 2, final newline). Throws UserError naming the
/// file when a "linear_scale" it holds is not a finite number > 0, or on an I/O failure.
void write_truth_record(const std::filesystem::path& path, const nlohmann::ordered_json& record);

/// The "linear_scale" of a truth record. Throws UserError naming the file when it is missing,
/// not JSON (a damaged or short file), has no number linear_scale, or the number is not finite
/// and > 0.
double read_linear_scale(const std::filesystem::path& path);

}  // namespace relight::artifacts
