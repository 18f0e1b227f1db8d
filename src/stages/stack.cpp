#include "stages/stack.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "base/error.h"
#include "math/resize.h"
#include "stages/background.h"
#include "stages/image_scale.h"
#include "stages/params.h"
#include "stages/shared_params.h"

namespace relight::stages {

using artifacts::object_pixels;
using artifacts::Stack;
using artifacts::write_pixel_list;
using artifacts::write_stack;

void linearise_gamma(Image& image, double gamma) {
  assert(gamma > 0);
  const float g = static_cast<float>(gamma);
  for (float& v : image.data) v = v > 0.0f ? std::pow(v, g) : 0.0f;
}

Stack map_stack_input(const StageIO& io) {
  const auto& pixels = io.input_list("pixels");
  if (pixels.size() > 1)
    fail("stack: input 'pixels' takes one pixel list, found {}", pixels.size());
  return Stack::map_file(io.input("stack"), pixels.empty()
                                                ? std::nullopt
                                                : std::optional<std::filesystem::path>(pixels[0]));
}

namespace {
constexpr SlotDecl kStackInputs[] = {
    {"images", Arity::many, ArtifactType::image},
    {"mask", Arity::optional, ArtifactType::image},
};
constexpr OutputDecl kStackOutputs[] = {
    {"stack", "stack.rla", ArtifactType::stack},
    {"pixels", "pixels.rla", ArtifactType::pixel_list, true},
};
constexpr ParamDecl kStackParams[] = {
    {.name = "precision",
     .type = ParamType::choice,
     .default_json = R"("f32")",
     .choices = "f32|f16",
     .user = true,
     .doc = "Storage of the stack."},
    {.name = "linearise",
     .type = ParamType::choice,
     .default_json = R"("auto")",
     .choices = "auto|gamma|none",
     .user = true,
     .doc = "How the images are linearised."},
    {.name = "gamma",
     .type = ParamType::number,
     .default_json = R"(2.2)",
     .lo = 0.01,
     .hi = 10.0,
     .doc = "Exponent of linearise gamma (capture.camera.gamma)."},
    kImageScaleParam,
};
}  // namespace

RELIGHT_STAGE_KIND(stack) = {"stack", 1, kStackInputs, kStackOutputs, kStackParams, run_stack};

void run_stack(const StageIO& io) {
  ParamReader p(relight_stage_kind_stack, io.params);
  const std::string precision = p.choice("precision");
  const std::string linearise = p.choice("linearise");
  const double gamma = p.number("gamma");
  // Image scale: every image (after linearisation) and the mask reduced by the same box filter.
  const double scale = image_scale_param(p);
  p.finish();
  const auto& paths = io.input_list("images");
  if (paths.empty()) fail("stack: no images given");
  const io::ImageInfo first = io::read_image_info(paths.front());
  const int width = math::scaled_extent(first.width, scale);
  const int height = math::scaled_extent(first.height, scale);
  std::vector<std::uint32_t> index;
  if (!io.input_list("mask").empty()) {
    const auto& mask_path = io.input("mask");
    const Image mask = object_mask_from_image(io::read_image(mask_path), first.width, first.height,
                                              mask_path.string());
    index = object_pixels(math::scale_area(mask, scale), mask_path.string());
  }
  const bool compacted = !index.empty();
  Stack stack =
      Stack::in_memory(static_cast<int>(paths.size()), width, height,
                       precision == "f16" ? io::DType::f16 : io::DType::f32, std::move(index));
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const io::ImageInfo info = io::read_image_info(paths[i]);
    if (info.width != first.width || info.height != first.height)
      fail(
          "{}: image is {}x{}, but {} (the first light's) is {}x{}; all images of a light "
          "stage must have one size",
          paths[i].string(), info.width, info.height, paths.front().string(), first.width,
          first.height);
    Image img = io::read_image(paths[i]);
    const bool integer = info.format == "png" || info.format == "tga" || info.format == "jpeg" ||
                         info.format == "tiff";
    if (linearise == "gamma" || (linearise == "auto" && integer)) linearise_gamma(img, gamma);
    stack.set_image(static_cast<int>(i), math::scale_area(img, scale));
    io.report(static_cast<double>(i + 1) / static_cast<double>(paths.size()),
              "image " + std::to_string(i + 1) + "/" + std::to_string(paths.size()));
  }
  write_stack(io.output("stack.rla"), stack);
  if (compacted) write_pixel_list(io.output("pixels.rla"), stack);
}

}  // namespace relight::stages
