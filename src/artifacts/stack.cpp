#include "artifacts/stack.h"

#include <algorithm>
#include <cassert>

#include "artifacts/stack_writer.h"
#include "base/error.h"

namespace relight::artifacts {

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

void Stack::drop_resident(int i) const noexcept {
  if (!mapped_ || i < 0 || i >= images_) return;
  const std::size_t row_bytes = 3 * stored_ * io::dtype_size(dtype_);
  mapped_->drop_resident(static_cast<const unsigned char*>(mapped_->data()) +
                             static_cast<std::size_t>(i) * row_bytes,
                         row_bytes);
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

void pack_image_row(const Image& linear, const std::vector<std::uint32_t>& index, io::DType dtype,
                    void* row) {
  const std::size_t p = linear.pixel_count();
  const std::size_t s = index.empty() ? p : index.size();
  const int ch = linear.channels;
  std::vector<float> plane(s);
  for (int c = 0; c < 3; ++c) {
    const std::size_t at = static_cast<std::size_t>(std::min(c, ch == 1 ? 0 : 2));
    if (index.empty())
      for (std::size_t q = 0; q < p; ++q) plane[q] = linear.data[q * ch + at];
    else
      for (std::size_t j = 0; j < s; ++j) plane[j] = linear.data[index[j] * ch + at];
    if (dtype == io::DType::f32)
      std::copy(plane.begin(), plane.end(), static_cast<float*>(row) + c * s);
    else
      io::halves_from_floats(plane.data(), static_cast<std::uint16_t*>(row) + c * s, s);
  }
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
  pack_image_row(linear, index_, dtype_,
                 dtype_ == io::DType::f32 ? static_cast<void*>(f32_row(i))
                                          : static_cast<void*>(f16_row(i)));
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
  write_pixel_list(path, v.width, v.height, stack.pixel_index());
}

}  // namespace relight::artifacts
