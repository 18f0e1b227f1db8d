#pragma once
/// A look at any linear intermediate (a merged radiance, a probe, an env map) without an EXR
/// viewer: an 8-bit display PNG and its statistics.
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// Per-channel statistics of a linear image. `energy` (radiance x sr, math::latlong_energy)
/// only for a lat-long map (width = 2 height), else empty.
struct ImageStats {
  int width = 0, height = 0, channels = 0;
  std::vector<double> min, max, mean, energy;
};

ImageStats image_stats(const Image& image);
nlohmann::json image_stats_json(const ImageStats& stats);

/// The preview's size: the image's, or `max_width` wide with the aspect kept (height at least
/// 1) when the image is wider.
std::pair<int, int> preview_size(int width, int height, int max_width);

/// Stage `preview`. Input "image" (one linear image or env map; read_image refuses NaN/Inf).
/// Params: stops (exposure of the PNG, default 0), max_width (default 512). Outputs
/// preview.png (area-resized to preview_size, times 2^stops, clamped, sRGB, 8-bit) and
/// stats.json (image_stats_json of the full-size image). Throws UserError naming the file when
/// the image cannot be read.
void run_preview(const StageIO& io);

}  // namespace relight::stages
