#include "stages/image_scale.h"

#include "base/error.h"
#include "io/image_io.h"
#include "math/resize.h"
#include "stages/background.h"

namespace relight::stages {

double image_scale_param(ParamReader& params) { return params.number("image_scale"); }

Image working_object_mask(const std::filesystem::path& path, int width, int height, double scale,
                          const std::string& what) {
  const Image raw = io::read_image(path);
  const int w = math::scaled_extent(raw.width, scale), h = math::scaled_extent(raw.height, scale);
  if (w != width || h != height) {
    if (scale == 1.0)
      fail("{}: the object mask is {}x{}, but the {} are {}x{}", path.string(), raw.width,
           raw.height, what, width, height);
    fail("{}: the object mask is {}x{}, {}x{} at image scale {}, but the {} are {}x{}",
         path.string(), raw.width, raw.height, w, h, scale, what, width, height);
  }
  return math::scale_area(object_mask_from_image(raw, raw.width, raw.height, path.string()), scale);
}

}  // namespace relight::stages
