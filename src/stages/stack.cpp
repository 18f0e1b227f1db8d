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

Stack Stack::in_memory(int images, int width, int height, io::DType dtype,
                       std::vector<std::uint32_t> pixel_index) {
  Stack s;
  s.images_ = images;
  s.width_ = width;
  s.height_ = height;
  s.dtype_ = dtype;
  const std::size_t p = static_cast<std::size_t>(width) * height;
  assert(std::is_sorted(pixel_index.begin(), pixel_index.end()));
  assert(pixel_index.empty() || pixel_index.back() < p);
  s.stored_ = pixel_index.empty() ? p : pixel_index.size();
  s.index_ = std::move(pixel_index);
  const std::size_t n = static_cast<std::size_t>(images) * 3 * s.stored_;
  if (dtype == io::DType::f32)
    s.f32_.assign(n, 0.0f);
  else
    s.f16_.assign(n, 0);
  return s;
}

Stack Stack::map_file(const std::filesystem::path& path,
                      const std::optional<std::filesystem::path>& pixels) {
  Stack s;
  s.mapped_.emplace(path);
  const auto& shape = s.mapped_->shape();
  const bool full = shape.size() == 4 && shape[1] == 3;
  const bool compact = shape.size() == 3 && shape[1] == 3;
  if (!full && !compact)
    fail(
        "{}: expected a stack array [images, 3, height, width] (or a compacted [images, 3, "
        "pixels]), found {} dims",
        path.string(), shape.size());
  s.images_ = static_cast<int>(shape[0]);
  s.dtype_ = s.mapped_->dtype();
  if (full) {
    if (pixels)
      fail("{}: a pixel list was given for a full stack {} (only compacted stacks have one)",
           pixels->string(), path.string());
    s.height_ = static_cast<int>(shape[2]);
    s.width_ = static_cast<int>(shape[3]);
    s.stored_ = static_cast<std::size_t>(s.width_) * s.height_;
    return s;
  }
  if (!pixels)
    fail(
        "{}: a compacted stack (object pixels only) needs its pixel list: give the stack "
        "node's pixels.rla as input 'pixels'",
        path.string());
  const io::MappedArray list(*pixels);
  if (list.shape().size() != 2 || list.dtype() != io::DType::f32)
    fail("{}: expected a pixel list, a float array [height, width]", pixels->string());
  s.height_ = static_cast<int>(list.shape()[0]);
  s.width_ = static_cast<int>(list.shape()[1]);
  const float* m = list.f32();
  const std::size_t p = static_cast<std::size_t>(s.width_) * s.height_;
  for (std::size_t q = 0; q < p; ++q)
    if (m[q] > 0.5f) s.index_.push_back(static_cast<std::uint32_t>(q));
  s.stored_ = shape[2];
  if (s.index_.size() != s.stored_)
    fail("{}: the pixel list holds {} pixels, but the stack {} stores {}", pixels->string(),
         s.index_.size(), path.string(), s.stored_);
  return s;
}

StackView Stack::view() const {
  StackView v;
  v.images = images_;
  v.width = width_;
  v.height = height_;
  v.dtype = dtype_;
  v.stored = stored_;
  v.pixel_index = index_.empty() ? nullptr : index_.data();
  if (mapped_) {
    if (dtype_ == io::DType::f32)
      v.f32 = mapped_->f32();
    else
      v.f16 = mapped_->f16();
  } else {
    v.f32 = f32_.empty() ? nullptr : f32_.data();
    v.f16 = f16_.empty() ? nullptr : f16_.data();
  }
  return v;
}

float* Stack::f32_row(int i) {
  assert(!mapped_ && dtype_ == io::DType::f32 && i >= 0 && i < images_);
  return f32_.data() + static_cast<std::size_t>(i) * 3 * stored_;
}

std::uint16_t* Stack::f16_row(int i) {
  assert(!mapped_ && dtype_ == io::DType::f16 && i >= 0 && i < images_);
  return f16_.data() + static_cast<std::size_t>(i) * 3 * stored_;
}

void Stack::set_planar(int i, const float* planar) {
  assert(!mapped_);
  const std::size_t p = static_cast<std::size_t>(width_) * height_;
  const float* src = planar;
  std::vector<float> compact;
  if (!index_.empty()) {
    compact.resize(3 * stored_);
    for (int c = 0; c < 3; ++c)
      for (std::size_t j = 0; j < stored_; ++j)
        compact[c * stored_ + j] = planar[c * p + index_[j]];
    src = compact.data();
  }
  if (dtype_ == io::DType::f32)
    std::copy(src, src + 3 * stored_, f32_row(i));
  else
    io::halves_from_floats(src, f16_row(i), 3 * stored_);
}

void Stack::set_image(int i, const Image& linear) {
  assert(!mapped_ && linear.width == width_ && linear.height == height_);
  const std::size_t p = static_cast<std::size_t>(width_) * height_;
  std::vector<float> planar(3 * p);
  for (std::size_t q = 0; q < p; ++q)
    for (int c = 0; c < 3; ++c)
      planar[c * p + q] =
          linear.data[q * linear.channels + std::min(c, linear.channels == 1 ? 0 : 2)];
  set_planar(i, planar.data());
}

std::vector<std::uint32_t> object_pixels(const Image& object_mask, const std::string& source) {
  assert(object_mask.channels == 1);
  std::vector<std::uint32_t> index;
  for (std::size_t q = 0; q < object_mask.pixel_count(); ++q)
    if (object_mask.data[q] > 0.0f) index.push_back(static_cast<std::uint32_t>(q));
  if (index.empty()) fail("{}: the object mask has no object pixel (all black)", source);
  return index;
}

void scatter_planar(const StackView& stack, const float* compact, float* full) {
  const std::size_t p = stack.pixels(), s = stack.stored;
  if (!stack.compacted()) {
    std::copy(compact, compact + 3 * p, full);
    return;
  }
  const std::uint32_t* idx = stack.pixel_index;
  for (int c = 0; c < 3; ++c) {
    const float* src = compact + c * s;
    float* dst = full + c * p;
    for (std::size_t j = 0; j < s; ++j) dst[idx[j]] = src[j];
  }
}

Image image_from_planar(const float* planar, int width, int height) {
  Image img(width, height, 3);
  const std::size_t p = img.pixel_count();
  for (std::size_t q = 0; q < p; ++q)
    for (int c = 0; c < 3; ++c) img.data[q * 3 + c] = planar[c * p + q];
  return img;
}

Image stack_image(const StackView& stack, int i) {
  assert(i >= 0 && i < stack.images);
  const std::size_t n = stack.stored_row_elements();
  std::vector<float> row(n);
  if (stack.dtype == io::DType::f32)
    std::copy(stack.f32 + i * n, stack.f32 + (i + 1) * n, row.begin());
  else
    io::floats_from_halves(stack.f16 + i * n, row.data(), n);
  if (!stack.compacted()) return image_from_planar(row.data(), stack.width, stack.height);
  std::vector<float> full(stack.row_elements(), 0.0f);
  scatter_planar(stack, row.data(), full.data());
  return image_from_planar(full.data(), stack.width, stack.height);
}

void linearise_gamma(Image& image, double gamma) {
  assert(gamma > 0);
  const float g = static_cast<float>(gamma);
  for (float& v : image.data) v = v > 0.0f ? std::pow(v, g) : 0.0f;
}

void write_stack(const std::filesystem::path& path, const Stack& stack) {
  StackView v = stack.view();
  io::ArrayHeader h{v.dtype, {}};
  if (v.compacted())
    h.shape = {static_cast<std::uint64_t>(v.images), 3, static_cast<std::uint64_t>(v.stored)};
  else
    h.shape = {static_cast<std::uint64_t>(v.images), 3, static_cast<std::uint64_t>(v.height),
               static_cast<std::uint64_t>(v.width)};
  io::write_array(path, h,
                  v.dtype == io::DType::f32 ? static_cast<const void*>(v.f32)
                                            : static_cast<const void*>(v.f16));
}

void write_pixel_list(const std::filesystem::path& path, const Stack& stack) {
  const StackView v = stack.view();
  assert(v.compacted());
  std::vector<float> mask(v.pixels(), 0.0f);
  for (std::size_t j = 0; j < v.stored; ++j) mask[v.pixel_index[j]] = 1.0f;
  io::write_array(
      path,
      {io::DType::f32, {static_cast<std::uint64_t>(v.height), static_cast<std::uint64_t>(v.width)}},
      mask.data());
}

Stack map_stack_input(const StageIO& io) {
  const auto& pixels = io.input_list("pixels");
  if (pixels.size() > 1)
    fail("stack: input 'pixels' takes one pixel list, found {}", pixels.size());
  return Stack::map_file(io.input("stack"), pixels.empty()
                                                ? std::nullopt
                                                : std::optional<std::filesystem::path>(pixels[0]));
}

void run_stack(const StageIO& io) {
  ParamReader p("stack", io.params);
  const std::string precision = p.choice("precision", "f32", {"f32", "f16"});
  const std::string linearise = p.choice("linearise", "auto", {"auto", "gamma", "none"});
  const double gamma = p.number_in("gamma", 2.2, 0.01, 10.0);
  // Image scale: every image (after linearisation) and the mask reduced by the same box filter.
  const double scale = image_scale_param(p, "stack");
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

}  // namespace relight::stages
