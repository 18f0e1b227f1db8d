#pragma once
/// Overlap and indirect-light removal (thesis 5.4.3, 5.4.4), on object images and lat-long
/// probes alike, after exposure and colour scaling: the full window minus the half window, and
/// the dark room (indirect light) minus from every other condition. Differences below zero
/// (noise, misregistration) stay signed by default, so that noise averages out through the
/// lighting basis and relighting (clamping here would add a positive bias to every condition);
/// only the output frames are clamped (stage frames). How much is negative is reported.
#include <cstddef>
#include <span>

#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// The difference and its negative part.
struct SubtractResult {
  Image difference;                ///< minuend - sum of subtrahends (max(0, .) when clamping)
  std::size_t clamped_values = 0;  ///< channel values that were negative (set to 0 if clamping)
  double clamped_sum = 0.0;        ///< sum of their magnitudes
  double kept_sum = 0.0;           ///< sum of the positive values
  /// clamped_sum / (clamped_sum + kept_sum): 0 when nothing is negative (or all is black).
  double clamped_fraction() const;
};

/// minuend - sum(subtrahends), clamped at 0 when `clamp_negative`. All images must have the size and channel count of
/// the minuend (throws UserError naming the subtrahend's index otherwise). Non-finite inputs
/// throw UserError. Alpha (4th channel) is copied from the minuend.
SubtractResult subtract_images(const Image& minuend, std::span<const Image* const> subtrahends,
                               bool clamp_negative = false);

/// Stage `subtract`. Inputs: "minuend" (one image), "subtrahends" (one or more). Params:
/// clamp_negative (false). Outputs: difference.exr and subtract.json {negative_values,
/// negative_fraction, clamped}.
void run_subtract(const StageIO& io);

}  // namespace relight::stages
