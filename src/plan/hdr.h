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

namespace relight::plan {

/// hdr_merge's params for brackets of relative exposures `exposures`: the camera's response,
/// gamma and smoothness, the exposures divided by `reference` (so merged radiances are in the
/// reference picture's units), the capture's invalid-pixel colour, and, when `pipeline` is
/// given, its stages.hdr_merge section (saturation and darkness as the stage's high and low).
/// Throws UserError naming the line when hdr_merge.weighting is not hat. One picture cannot calibrate a curve:
/// a single bracket of a calibrate response is taken as linear.
nlohmann::json hdr_params(const manifest::PipelineManifest* pipeline,
                          const manifest::CaptureManifest& capture,
                          const std::vector<double>& exposures, double reference);

/// Node `id` merging `brackets` with `params` (hdr_params), reading the capture's valid-pixel
/// mask when `valid_mask` is set.
NodeHandle add_hdr_merge(NodeBuilder& b, const std::string& id, nlohmann::json params,
                         const std::vector<manifest::Bracket>& brackets,
                         const std::optional<std::filesystem::path>& valid_mask, std::string loc);

}  // namespace relight::plan
