#pragma once
/// Free-form light stage (thesis 6.1): gathers the per-condition light.json files of the
/// highlight_direction nodes into the directions.json the light_directions stage writes (so
/// voronoi and integrate take a free-form capture unchanged), plus a table of where each
/// direction came from and how confident the detector was.
#include "stages/stage.h"

namespace relight::stages {

/// Stage `collect_directions`. Input: "lights", one light.json per condition in light order.
/// Params: none. Outputs: directions.json ({"directions": [...], "intensities": [...]}: all
/// intensities 1, a hand-held light is the same light in every picture; "skipped": the
/// indices of the pictures highlight_direction skipped, on_uncertain: skip) and
/// highlights.json ({"lights": [per condition: condition, source, direction, theta_deg,
/// phi_deg, confidence, ball_pixel, camera, detector, skipped], "skipped": [{condition, image,
/// reason}], "merged": [{conditions, direction, warning}], "camera": [{fov, conditions}, and a
/// {warning} when the field of view was not in the manifest], "summary": {count, used,
/// skipped, merged_groups, detected, manual, mean_confidence, min_confidence,
/// least_confident}}, the confidences over the pictures used).
///
/// Two or more conditions with the same direction (a repeated picture, or two manual lights at
/// one ball pixel) are merged, not refused: both keep their place in the stack, and integrate
/// shares their Voronoi cell equally (voronoi.h share_same_direction_weights), which is the
/// relight of their mean picture under one light; a warning names them. Skipped pictures and
/// merges are warned about on stderr. Throws UserError naming the file when a light.json is
/// malformed, or when every picture was skipped.
void run_collect_directions(const StageIO& io);

}  // namespace relight::stages
