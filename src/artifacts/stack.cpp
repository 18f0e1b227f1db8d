#include "artifacts/stack.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include "artifacts/stack_writer.h"
#include "base/error.h"

namespace relight::artifacts {

void Stack::set_shape(int images, int width, int height, std::vector<std::uint32_t> index) {
  const std::size_t p = static_cast<std::size_t>(width) * height;
  assert(std::is_sorted(index.begin(), index.end()));
  assert(index.empty() || index.back() < p);
  images_ = images;
  width_ = width;
  height_ = height;
  stored_ = index.empty() ? p : index.size();
  index_ = std::move(index);
}

Stack Stack::in_memory(int images, int width, int height, io::DType dtype,
                       std::vector<std::uint32_t> pixel_index) {
  assert(dtype != io::DType::u8);  // in_memory_codes
  Stack s;
  s.set_shape(images, width, height, std::move(pixel_index));
  s.dtype_ = dtype;
  const std::size_t n = static_cast<std::size_t>(images) * 3 * s.stored_;
  if (dtype == io::DType::f32)
    s.f32_.assign(n, 0.0f);
  else
    s.f16_.assign(n, 0);
  return s;
}

Stack Stack::in_memory_codes(int images, int width, int height, std::vector<float> code_values,
                             std::vector<std::uint32_t> pixel_index) {
  assert(code_values.size() == 256 && std::all_of(code_values.begin(), code_values.end(),
                                                  [](float v) { return std::isfinite(v); }));
  Stack s;
  s.set_shape(images, width, height, std::move(pixel_index));
  s.dtype_ = io::DType::u8;
  s.u8_.assign(static_cast<std::size_t>(images) * 3 * s.stored_, 0);
  s.code_values_ = std::move(code_values);
  return s;
}

void StackView::widen(std::size_t at, std::size_t count, float* out) const {
  switch (dtype) {
    case io::DType::f32:
      std::copy_n(f32 + at, count, out);
      return;
    case io::DType::f16:
      io::floats_from_halves(f16 + at, out, count);
      return;
    case io::DType::u8:
      io::floats_from_codes(u8 + at, code_values, out, count);
      return;
  }
}

float StackView::value(std::size_t at) const {
  switch (dtype) {
    case io::DType::f32:
      return f32[at];
    case io::DType::f16:
      return io::float_from_half(f16[at]);
    case io::DType::u8:
      return code_values[u8[at]];
  }
  return 0.0f;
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
  const std::size_t table = dtype_ == io::DType::u8 ? io::kCodeTableBytes : 0;
  mapped_->drop_resident(static_cast<const unsigned char*>(mapped_->data()) + table +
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
    if (dtype_ == io::DType::f32) {
      v.f32 = mapped_->f32();
    } else if (dtype_ == io::DType::f16) {
      v.f16 = mapped_->f16();
    } else {
      v.u8 = mapped_->codes();
      v.code_values = mapped_->code_values();
    }
  } else {
    v.f32 = f32_.empty() ? nullptr : f32_.data();
    v.f16 = f16_.empty() ? nullptr : f16_.data();
    v.u8 = u8_.empty() ? nullptr : u8_.data();
    v.code_values = code_values_.empty() ? nullptr : code_values_.data();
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

std::uint8_t* Stack::u8_row(int i) {
  assert(!mapped_ && dtype_ == io::DType::u8 && i >= 0 && i < images_);
  return u8_.data() + static_cast<std::size_t>(i) * 3 * stored_;
}

void pack_image_row(const Image& linear, const std::vector<std::uint32_t>& index, io::DType dtype,
                    void* row) {
  const std::size_t p = linear.pixel_count();
  const std::size_t s = index.empty() ? p : index.size();
  const int ch = linear.channels;
  assert(dtype != io::DType::u8);  // floats have no codes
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
  assert(!mapped_ && dtype_ != io::DType::u8);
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
  stack.widen(static_cast<std::size_t>(i) * n, n, row.data());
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
  if (v.dtype == io::DType::u8) {
    std::vector<unsigned char> payload(h.payload_bytes());
    std::memcpy(payload.data(), v.code_values, io::kCodeTableBytes);
    std::memcpy(payload.data() + io::kCodeTableBytes, v.u8, payload.size() - io::kCodeTableBytes);
    io::write_array(path, h, payload.data());
    return;
  }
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
