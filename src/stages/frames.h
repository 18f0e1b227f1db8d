#pragma once
/// The `frames` stage: what a user looks at, made from the stack and the weights in one pass:
/// EXR (half or float) and a tone-mapped PNG per frame, a contact sheet, and a video of the
/// rotation when ffmpeg is installed.
///
/// The frame set itself (a folder of NNNN.exr with frames.json) is artifacts/frames.h.
#include <filesystem>
#include <string>
#include <vector>

#include "artifacts/frames.h"
#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// A contact sheet of `frames` (all the same size, RGB, linear): at most `max_tiles` frames
/// evenly spaced over the set, each box-filtered down to at most `tile_width` pixels wide,
/// on a grid of ceil(sqrt(n)) columns with 2-pixel black gutters. `frames` must not be empty.
Image contact_sheet(const std::vector<Image>& frames, int tile_width);

/// True when an `ffmpeg` executable is on PATH.
bool ffmpeg_available();

/// Stage `frames`: relighting, background and encoding in one pass (issue 16, item 2), so no
/// full-resolution float frame set passes through the cache: every frame is relit
/// (relight_frames, relight.h), composited over the env map (background_at_rotation) and
/// encoded (FrameEncoder, frames_encode.h) while in memory.
/// Inputs: "stack", "pixels" (compacted stacks), "weights", "angles" (as `relight`), and for the
/// background "envmap" (the working-resolution map), "background" (the background stage's
/// table) and "mask" (the capture's object mask), all three or none. Params: normalise,
/// exposure_stops, precision (as `relight`), image_scale (the mask is reduced to it as the
/// stack's was), exr (half | float, default half), png (bool, default true), display_stops (PNG
/// exposure, default 0), contact_sheet (bool, default true), video (auto | yes | no; auto =
/// when ffmpeg is present and there are >= 2 frames), fps (default 30). Output: "frames/" with
/// NNNN.exr (ZIP, zlib level 1), NNNN.png (Up filter, zlib level 1), contact_sheet.png, rotation.mp4 and frames.json.
/// Throws UserError when video is yes and ffmpeg is missing.
void run_frames(const StageIO& io);

}  // namespace relight::stages
