#include "artifacts/stack_writer.h"

#include <cassert>

namespace relight::artifacts {

namespace {
io::ArrayHeader stack_header(int images, int width, int height, io::DType dtype,
                             const std::vector<std::uint32_t>& index) {
  io::ArrayHeader h{dtype, {}};
  if (!index.empty())
    h.shape = {static_cast<std::uint64_t>(images), 3, static_cast<std::uint64_t>(index.size())};
  else
    h.shape = {static_cast<std::uint64_t>(images), 3, static_cast<std::uint64_t>(height),
               static_cast<std::uint64_t>(width)};
  return h;
}
}  // namespace

StackWriter::StackWriter(const std::filesystem::path& path, int images, int width, int height,
                         io::DType dtype, std::vector<std::uint32_t> pixel_index)
    : images_(images),
      dtype_(dtype),
      index_(std::move(pixel_index)),
      stored_(index_.empty() ? static_cast<std::size_t>(width) * height : index_.size()),
      file_(path, stack_header(images, width, height, dtype, index_)) {}

float* StackWriter::f32_row(int i) {
  assert(dtype_ == io::DType::f32 && i >= 0 && i < images_);
  return static_cast<float*>(file_.data()) + static_cast<std::size_t>(i) * 3 * stored_;
}

std::uint16_t* StackWriter::f16_row(int i) {
  assert(dtype_ == io::DType::f16 && i >= 0 && i < images_);
  return static_cast<std::uint16_t*>(file_.data()) + static_cast<std::size_t>(i) * 3 * stored_;
}

float* StackWriter::code_values() {
  assert(dtype_ == io::DType::u8);
  return static_cast<float*>(file_.data());
}

std::uint8_t* StackWriter::u8_row(int i) {
  assert(dtype_ == io::DType::u8 && i >= 0 && i < images_);
  return static_cast<std::uint8_t*>(file_.data()) + io::kCodeTableBytes +
         static_cast<std::size_t>(i) * 3 * stored_;
}

void write_pixel_list(const std::filesystem::path& path, int width, int height,
                      const std::vector<std::uint32_t>& pixel_index) {
  std::vector<float> mask(static_cast<std::size_t>(width) * height, 0.0f);
  for (std::uint32_t p : pixel_index) mask[p] = 1.0f;
  io::write_array(path,
                  {io::DType::f32, {static_cast<std::uint64_t>(height),
                                    static_cast<std::uint64_t>(width)}},
                  mask.data());
}

}  // namespace relight::artifacts
