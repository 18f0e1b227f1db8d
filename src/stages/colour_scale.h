#pragma once
/// Colour scaling factors (thesis 5.4.2, eq. 5.1-5.3): a tinted light (orange house lights)
/// is made white by the per-channel ratio of a white wall patch's mean colour under the
/// reference condition to its mean colour under the tinted condition:
///   alpha_c = mean_c(patch | reference) / mean_c(patch | tinted).
#include <array>

#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// A rectangle of pixels: top-left (x, y), width w, height h; top row 0.
struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;
};

/// Mean of the first three channels (or the one channel, repeated) over `rect` of `image`.
/// Throws UserError when the rectangle is empty or not inside the image, or a value is not
/// finite.
std::array<double, 3> patch_mean(const Image& image, PixelRect rect);

/// alpha_c = reference_c / tinted_c per channel. Throws UserError when a tinted channel mean
/// is not positive (the patch is black in that channel: no factor can be derived) or a
/// reference mean is negative.
std::array<double, 3> colour_scale_factors(const std::array<double, 3>& reference_mean,
                                           const std::array<double, 3>& tinted_mean);

/// Multiplies channel c of `image` by factors[c] (1-channel images by their mean).
void scale_channels(Image& image, const std::array<double, 3>& factors);

/// Stage `colour_scale`. Inputs: "tinted" (the tinted condition's object image, exposure
/// scaled), "reference" (the reference condition's), "targets" (images to correct: the tinted
/// object image and its probe). Params: rect [x, y, w, h] (the wall patch). Outputs:
/// scaled_<k>.exr per target, colour_scale.json {factors, reference_mean, tinted_mean}.
void run_colour_scale(const StageIO& io);

}  // namespace relight::stages
