#pragma once
/// The HDR merge block every pipeline with brackets shares (office room, free form, the
/// simulated office's probes): hdr_merge's params from the capture's camera and the brackets'
/// relative exposures, and the node over a list of brackets.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

/// hdr_merge's params for brackets of relative exposures `exposures`: the camera's response,
/// gamma and smoothness, the exposures divided by `reference` (so merged radiances are in the
/// reference picture's units), the capture's invalid-pixel colour, and, when `pipeline` is
/// given, its stages.hdr_merge section (saturation and darkness as the stage's high and low).
/// Throws UserError naming the line when hdr_merge.weighting is not hat. With `condition`,
/// its align and deghost settings. A calibrate response stays "calibrate" here; the plan's
/// last step (share_camera_response) turns it into the capture's one response.
nlohmann::json hdr_params(const manifest::PipelineManifest* pipeline,
                          const manifest::CaptureManifest& capture,
                          const std::vector<double>& exposures, double reference,
                          const manifest::Condition* condition = nullptr);

/// One response per camera: when hdr_merge nodes of `plan` calibrate, adds node
/// "response/camera" (stage response) solved from the brackets of all of them (object and
/// probe brackets of every condition), and makes each read it (response: table). A node of one
/// floating-point picture is linear. When no node has two brackets nothing can be calibrated
/// and every one is taken as linear. Records the decision in plan.decisions["camera.response"].
void share_camera_response(Plan& plan, const manifest::CaptureManifest& capture);

/// Node `id` merging `brackets` with `params` (hdr_params), reading the capture's valid-pixel
/// mask when `valid_mask` is set.
NodeHandle add_hdr_merge(NodeBuilder& b, const std::string& id, nlohmann::json params,
                         const std::vector<manifest::Bracket>& brackets,
                         const std::optional<std::filesystem::path>& valid_mask, std::string loc);

}  // namespace relight::plan
