#pragma once
/// The frames a relighting produces, and the `frames` stage that turns them into what a user
/// looks at: EXR (half or float) and a tone-mapped PNG per frame, a contact sheet, and a video
/// of the rotation when ffmpeg is installed.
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

/// Encodes `png_pattern` (a printf pattern such as "/tmp/x/%04d.png", frames from 0) into
/// `video` (.mp4) at `fps` frames per second with H.264 (libx264, yuv420p, even size), or
/// MPEG-4 part 2 when libx264 is missing. Throws UserError with ffmpeg's last output lines
/// when it fails.
void encode_video(const std::string& png_pattern, const std::filesystem::path& video, int fps);

/// Stage `frames`. Input: "frames" (a frame set). Params: exr (half | float, default half), png
/// (bool, default true), display_stops (PNG exposure, default 0), contact_sheet (bool, default
/// true), video (auto | yes | no; auto = when ffmpeg is present and there are >= 2 frames),
/// fps (default 30, >= 24). Output: "frames/" with NNNN.exr, NNNN.png, contact_sheet.png,
/// rotation.mp4 and frames.json. Throws UserError when video is yes and ffmpeg is missing.
void run_frames(const StageIO& io);

}  // namespace relight::stages
