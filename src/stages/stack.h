#pragma once
/// Stage `stack`: the capture's images in light order as one stack artifact (artifacts/stack.h
/// says how it is laid out and why), optionally compacted to the object mask's pixels.
#include "artifacts/stack.h"
#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// Display-encoded code values in [0, 1] to linear radiance: v^gamma (thesis eq. 4.1 with
/// gamma 2.2 for the light-stage data). gamma must be > 0 (asserted).
void linearise_gamma(Image& image, double gamma);

/// Maps the stack of a stage's inputs: "stack" (stack.rla) and, for a compacted stack,
/// "pixels" (pixels.rla).
artifacts::Stack map_stack_input(const StageIO& io);

/// Stage `stack`. Inputs: "images" (one image per light, in light order) and optionally
/// "mask" (the capture's object mask: the stack then stores only its non-zero pixels).
/// Params: precision (auto | f32 | f16, default auto: u8 codes with their table when every
/// image is 8-bit by its header, decoded alike and not rescaled, else f32), linearise (auto | gamma | none; auto applies the
/// gamma to 8/16-bit integer formats such as PNG, TGA, JPEG, TIFF and not to EXR/HDR/PFM),
/// gamma (default 2.2), image_scale (in (0, 1], default 1: images, after linearisation, and the
/// mask reduced by math::scale_area; the stack and its pixel list are then that size).
/// Outputs: stack.rla, and with a mask pixels.rla. Throws UserError naming
/// the image that differs in size from the first, or the mask when it has another size or no
/// object pixel.
void run_stack(const StageIO& io);

}  // namespace relight::stages
