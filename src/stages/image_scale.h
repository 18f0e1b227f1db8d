#pragma once
/// The image scale of the object images (the pipeline's render.image_scale): every stage that
/// reads object images or the object mask reduces them by the same exact box filter
/// (math::scale_area, on linear values) so the stack, its pixel list, the background's mask and
/// evaluate's mask line up pixel for pixel. Probes and env maps are not affected.
#include <filesystem>
#include <string>

#include "math/image.h"
#include "stages/params.h"

namespace relight::stages {

/// Param "image_scale" (kImageScaleParam, render.image_scale): a number in (0, 1], default 1
/// (capture resolution). Throws UserError naming the stage otherwise.
double image_scale_param(ParamReader& params);

/// The capture's object mask `path` (grey, RGB or RGBA; see object_mask_from_image) as one
/// channel in [0, 1], reduced by the area filter to image scale `scale`: each pixel then holds
/// the object's coverage. Throws UserError naming the file when the result is not `width` x
/// `height` (`what` names those images in the message, e.g. "relit frames").
Image working_object_mask(const std::filesystem::path& path, int width, int height, double scale,
                          const std::string& what);

}  // namespace relight::stages
