#pragma once
/// Stage `response`: one camera response per camera, solved once from the brackets of every
/// condition and probe of a capture (math/response_calibrate.h), read by every hdr_merge node
/// of the capture (their response input), so object and probe share one curve.
/// Inputs: "brackets" (every set's images, set after set). Params: sets (the number of images
/// of each set, in order), exposures (one per image, relative within its set), solver (auto |
/// debevec_malik | robertson | mitsunaga_nayar), smoothness, samples, seed, darkness,
/// saturation, invalid_colour. Output response.json: the solver used and why (every solver's
/// held-out residual), the sample points, and "curve": 3 x 256 natural-log exposures.
#include "stages/stage.h"

namespace relight::stages {

void run_response(const StageIO& io);

}  // namespace relight::stages
