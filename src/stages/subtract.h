#pragma once
/// Overlap and indirect-light removal (thesis 5.4.3, 5.4.4), on object images and lat-long
/// probes alike, after exposure and colour scaling: the full window minus the half window, and
/// the dark room (indirect light) minus from every other condition. Differences below zero
/// (noise, misregistration) are clamped to 0, and how much was clamped is reported.
#include <cstddef>
#include <span>

#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// The difference and what clamping took away.
struct SubtractResult {
  Image difference;                ///< max(0, minuend - sum of subtrahends), colour channels
  std::size_t clamped_values = 0;  ///< channel values that were negative and set to 0
  double clamped_sum = 0.0;        ///< sum of their magnitudes
  double kept_sum = 0.0;           ///< sum of the remaining (positive) values
  /// clamped_sum / (clamped_sum + kept_sum): 0 when nothing was clamped (or all is black).
  double clamped_fraction() const;
};

/// minuend - sum(subtrahends), clamped at 0. All images must have the size and channel count of
/// the minuend (throws UserError naming the subtrahend's index otherwise). Non-finite inputs
/// throw UserError. Alpha (4th channel) is copied from the minuend.
SubtractResult subtract_images(const Image& minuend, std::span<const Image* const> subtrahends);

/// Stage `subtract`. Inputs: "minuend" (one image), "subtrahends" (one or more). No params.
/// Outputs: difference.exr and subtract.json {clamped_values, clamped_fraction}.
void run_subtract(const StageIO& io);

}  // namespace relight::stages
