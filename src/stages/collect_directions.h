#pragma once
/// Free-form light stage (thesis 6.1): gathers the per-condition light.json files of the
/// highlight_direction nodes into the directions.json the light_directions stage writes (so
/// voronoi and integrate take a free-form capture unchanged), plus a table of where each
/// direction came from and how confident the detector was.
#include "stages/stage.h"

namespace relight::stages {

/// Stage `collect_directions`. Input: "lights", one light.json per condition in light order.
/// Params: none. Outputs: directions.json ({"directions": [...], "intensities": [...]}: all
/// intensities 1, a hand-held light is the same light in every picture) and highlights.json
/// ({"lights": [per condition: condition, source, direction, theta_deg, phi_deg, confidence,
/// ball_pixel, detector], "summary": {count, detected, manual, mean_confidence,
/// min_confidence, least_confident}}). Throws UserError naming the file when a light.json is
/// malformed, or when two conditions give the same direction (their Voronoi cells would be
/// undefined).
void run_collect_directions(const StageIO& io);

}  // namespace relight::stages
