#pragma once
/// Stage kind `truth`, the ground-truth frames of a synthetic capture: it lives beside synth
/// because it renders synth's analytic scene (the stages library must not depend on synth).
/// Its declaration (RELIGHT_STAGE_KIND in truth_stage.cpp) is in the generated kind table.

#include <filesystem>
#include <string_view>

#include "stages/stage.h"

namespace relight::synth {

/// The table a synth capture of kind `capture_kind` ("light_stage", "office_room",
/// "free_form") writes beside its ground-truth scene `scene`: truth/<kind>.json, whose
/// linear_scale maps radiance to the capture's image units (the truth stage's "light_stage"
/// input).
std::filesystem::path truth_scale_table(const std::filesystem::path& scene,
                                        std::string_view capture_kind);

/// Stage `truth`: ground-truth relit frames of a synthetic light-stage capture, in the units
/// of the relight stage's frames so that evaluate (mode truth) can compare them directly.
/// Inputs: "scene" (the synth scene file of capture.yaml's ground_truth), "envmap" (the
/// working-resolution envmap.exr of the voronoi stage, linear radiance), "weights" and
/// "angles" (weights.rla and weights.json of the integrate stage: the rotations, degrees
/// about +y, and the per-frame normalisation), optional "light_stage" (truth/light_stage.json
/// of the synth capture, whose linear_scale maps radiance to the capture's linear image
/// units; 1 without it). Params: normalise (max_channel_sum | none) and exposure_stops, the
/// same values as the relight node's. Frame k is
///   truth_k = TruthRenderer::render(envmap, angle_k) * linear_scale * 2^exposure / alpha_k
/// with alpha_k the largest per-channel sum of frame k's weights under max_channel_sum (the
/// very factor relight divides by) and 1 under none; 0 outside the object mask. Outputs
/// truth_<kkkk>.exr (frame_file_name numbering). Throws UserError naming the file when an
/// input is malformed or a value is not finite.
void run_truth(const stages::StageIO& io);

}  // namespace relight::synth
