#pragma once
/// The reflectance field as one contiguous array (DESIGN "Core model", ImageStack): N images of
/// W x H linear RGB, stored CHANNEL-PLANAR, element (image i, channel c, pixel p) at
/// (i * 3 + c) * P + p with P = W * H (pixels row-major, top row first).
///
/// Why planar: the weights are per channel (eq. 4.14-4.16), so relighting is three products
/// (K x N)(N x P), one per colour plane. With planar rows each plane of every image is a
/// contiguous run, so the three products read the stack in place through the BLAS leading
/// dimension (3P) with no copy; an interleaved stack would need strided columns BLAS cannot
/// address, i.e. a de-interleaving copy of the whole stack (or a (3K x N) x (N x 3P) product
/// with 3x the flops on mostly-zero weights).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// Read-only view of a stack (owned elsewhere: memory or a mapping).
struct StackView {
  int images = 0;
  int width = 0;
  int height = 0;
  io::DType dtype = io::DType::f32;
  const float* f32 = nullptr;          ///< when dtype == f32
  const std::uint16_t* f16 = nullptr;  ///< when dtype == f16 (IEEE half bits)

  /// Pixels per image (W * H).
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
  /// Elements per image row of the matrix (3 P).
  std::size_t row_elements() const { return 3 * pixels(); }
  /// Bytes of the whole stack in its stored precision.
  std::size_t bytes() const { return images * row_elements() * io::dtype_size(dtype); }
};

/// A stack that owns its elements (in memory) or maps a stack file (read-only).
class Stack {
 public:
  /// An all-zero in-memory stack of `images` images of W x H in precision `dtype`.
  static Stack in_memory(int images, int width, int height, io::DType dtype);
  /// Maps a stack file written by write_stack. Throws UserError naming the file when it is
  /// not a 4-d array [N, 3, H, W].
  static Stack map_file(const std::filesystem::path& path);

  /// The view of the elements.
  StackView view() const;
  /// Stores image i (linear RGB, or grey which fills all three planes; alpha is dropped) into
  /// row i, converting to the stack's precision. The image must match the stack's size and
  /// the stack must be in memory (asserted).
  void set_image(int i, const Image& linear);
  /// Mutable row i (3P floats) of an in-memory f32 stack (asserted).
  float* f32_row(int i);
  /// Mutable row i (3P halves) of an in-memory f16 stack (asserted).
  std::uint16_t* f16_row(int i);

 private:
  int images_ = 0, width_ = 0, height_ = 0;
  io::DType dtype_ = io::DType::f32;
  std::vector<float> f32_;
  std::vector<std::uint16_t> f16_;
  std::optional<io::MappedArray> mapped_;
};

/// Image i of a stack back as an interleaved linear RGB Image.
Image stack_image(const StackView& stack, int i);

/// Interleaved RGB image from a planar 3P row (R plane, G plane, B plane).
Image image_from_planar(const float* planar, int width, int height);

/// Display-encoded code values in [0, 1] to linear radiance: v^gamma (thesis eq. 4.1 with
/// gamma 2.2 for the light-stage data). gamma must be > 0 (asserted).
void linearise_gamma(Image& image, double gamma);

/// Writes the stack as an array blob [N, 3, H, W] in its own precision (atomic).
void write_stack(const std::filesystem::path& path, const Stack& stack);

/// Stage `stack`. Inputs: "images" (one image per light, in light order). Params: precision
/// (f32 | f16, default f32), linearise (auto | gamma | none; auto applies the gamma to 8/16-bit
/// integer formats such as PNG, TGA, JPEG, TIFF and not to EXR/HDR/PFM), gamma (default 2.2).
/// Output: stack.rla. Throws UserError naming the image that differs in size from the first.
void run_stack(const StageIO& io);

}  // namespace relight::stages
