#pragma once
/// Mirror-ball probe -> lat-long map (thesis 5.3.4), for office-room conditions: the ball's
/// circle comes from the capture manifest; the unwrap itself is math::latlong_from_ball.
#include "stages/stage.h"

namespace relight::stages {

/// Stage `probe_unwrap`. Input: "ball" (the merged linear image holding the mirror ball).
/// Params: circle [cx, cy, r] (pixels, top row 0, required), resolution [W, H] (the lat-long
/// size, W = 2H; default [256, 128]). Output: latlong.exr. Throws UserError when the circle is
/// not [cx, cy, r] with r > 0 inside the image, or the resolution is not W = 2H >= 2.
void run_probe_unwrap(const StageIO& io);

}  // namespace relight::stages
