#pragma once
/// A stack written in place (artifacts/stack.h's layout): stack.rla is made at its full size
/// and mapped writable, so the stack stage decodes each image straight into its rows (no
/// in-memory copy of the stack, no second write of it).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "io/image_io.h"

namespace relight::artifacts {

class StackWriter {
 public:
  /// A stack of `images` images of W x H in `dtype` at `path` ([N, 3, H, W], or with a
  /// non-empty ascending `pixel_index` the compacted [N, 3, S]). Throws UserError naming the
  /// file when it cannot be made.
  StackWriter(const std::filesystem::path& path, int images, int width, int height,
              io::DType dtype, std::vector<std::uint32_t> pixel_index);
  /// Row i (3 S values: R plane, G plane, B plane) of an f32 / f16 stack (asserted).
  float* f32_row(int i);
  std::uint16_t* f16_row(int i);
  /// Row i (3 S codes) of a u8 stack, and the table of its codes' values (256 floats, to be
  /// filled with finite values before commit) (asserted).
  std::uint8_t* u8_row(int i);
  float* code_values();
  io::DType dtype() const { return dtype_; }
  /// Stored pixels per plane (S; W * H for a full stack).
  std::size_t stored() const { return stored_; }
  /// The compacted stack's pixel list (empty for a full stack).
  const std::vector<std::uint32_t>& pixel_index() const { return index_; }
  /// Publishes the file (see io::WritableArray::commit).
  void commit() { file_.commit(); }

 private:
  int images_;
  io::DType dtype_;
  std::vector<std::uint32_t> index_;
  std::size_t stored_;
  io::WritableArray file_;
};

/// Writes a compacted stack's pixel list (pixels.rla, [H, W] floats, 1 = stored) (atomic).
void write_pixel_list(const std::filesystem::path& path, int width, int height,
                      const std::vector<std::uint32_t>& pixel_index);

}  // namespace relight::artifacts
