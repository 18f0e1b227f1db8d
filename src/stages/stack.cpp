#include "stages/stack.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "base/error.h"
#include "stages/params.h"

namespace relight::stages {

Stack Stack::in_memory(int images, int width, int height, io::DType dtype) {
  Stack s;
  s.images_ = images;
  s.width_ = width;
  s.height_ = height;
  s.dtype_ = dtype;
  const std::size_t n = static_cast<std::size_t>(images) * 3 * width * height;
  if (dtype == io::DType::f32)
    s.f32_.assign(n, 0.0f);
  else
    s.f16_.assign(n, 0);
  return s;
}

Stack Stack::map_file(const std::filesystem::path& path) {
  Stack s;
  s.mapped_.emplace(path);
  const auto& shape = s.mapped_->shape();
  if (shape.size() != 4 || shape[1] != 3)
    fail("{}: expected a stack array [images, 3, height, width], found {} dims", path.string(),
         shape.size());
  s.images_ = static_cast<int>(shape[0]);
  s.height_ = static_cast<int>(shape[2]);
  s.width_ = static_cast<int>(shape[3]);
  s.dtype_ = s.mapped_->dtype();
  return s;
}

StackView Stack::view() const {
  StackView v;
  v.images = images_;
  v.width = width_;
  v.height = height_;
  v.dtype = dtype_;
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
  return f32_.data() + static_cast<std::size_t>(i) * 3 * width_ * height_;
}

std::uint16_t* Stack::f16_row(int i) {
  assert(!mapped_ && dtype_ == io::DType::f16 && i >= 0 && i < images_);
  return f16_.data() + static_cast<std::size_t>(i) * 3 * width_ * height_;
}

void Stack::set_image(int i, const Image& linear) {
  assert(!mapped_ && linear.width == width_ && linear.height == height_);
  const std::size_t p = static_cast<std::size_t>(width_) * height_;
  std::vector<float> planar(3 * p);
  for (std::size_t q = 0; q < p; ++q)
    for (int c = 0; c < 3; ++c)
      planar[c * p + q] =
          linear.data[q * linear.channels + std::min(c, linear.channels == 1 ? 0 : 2)];
  if (dtype_ == io::DType::f32)
    std::copy(planar.begin(), planar.end(), f32_row(i));
  else
    io::halves_from_floats(planar.data(), f16_row(i), planar.size());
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
  const std::size_t n = stack.row_elements();
  std::vector<float> row(n);
  if (stack.dtype == io::DType::f32)
    std::copy(stack.f32 + i * n, stack.f32 + (i + 1) * n, row.begin());
  else
    io::floats_from_halves(stack.f16 + i * n, row.data(), n);
  return image_from_planar(row.data(), stack.width, stack.height);
}

void linearise_gamma(Image& image, double gamma) {
  assert(gamma > 0);
  const float g = static_cast<float>(gamma);
  for (float& v : image.data) v = v > 0.0f ? std::pow(v, g) : 0.0f;
}

void write_stack(const std::filesystem::path& path, const Stack& stack) {
  StackView v = stack.view();
  io::ArrayHeader h{v.dtype,
                    {static_cast<std::uint64_t>(v.images), 3, static_cast<std::uint64_t>(v.height),
                     static_cast<std::uint64_t>(v.width)}};
  io::write_array(path, h,
                  v.dtype == io::DType::f32 ? static_cast<const void*>(v.f32)
                                            : static_cast<const void*>(v.f16));
}

void run_stack(const StageIO& io) {
  ParamReader p("stack", io.params);
  const std::string precision = p.choice("precision", "f32", {"f32", "f16"});
  const std::string linearise = p.choice("linearise", "auto", {"auto", "gamma", "none"});
  const double gamma = p.number_in("gamma", 2.2, 0.01, 10.0);
  p.finish();
  const auto& paths = io.input_list("images");
  if (paths.empty()) fail("stack: no images given");
  const io::ImageInfo first = io::read_image_info(paths.front());
  Stack stack = Stack::in_memory(static_cast<int>(paths.size()), first.width, first.height,
                                 precision == "f16" ? io::DType::f16 : io::DType::f32);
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
    stack.set_image(static_cast<int>(i), img);
    io.report(static_cast<double>(i + 1) / static_cast<double>(paths.size()),
              "image " + std::to_string(i + 1) + "/" + std::to_string(paths.size()));
  }
  write_stack(io.output("stack.rla"), stack);
}

}  // namespace relight::stages
