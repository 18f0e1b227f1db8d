#pragma once
/// The stack artifact: the reflectance field as one contiguous array (DESIGN "Core model",
/// ImageStack): N images of W x H linear RGB, stored CHANNEL-PLANAR, element (image i, channel c,
/// pixel p) at (i * 3 + c) * P + p with P = W * H (pixels row-major, top row first).
///
/// Why planar: the weights are per channel (eq. 4.14-4.16), so relighting is three products
/// (K x N)(N x P), one per colour plane. With planar rows each plane of every image is a
/// contiguous run, so the three products read the stack in place through the BLAS leading
/// dimension (3P) with no copy; an interleaved stack would need strided columns BLAS cannot
/// address, i.e. a de-interleaving copy of the whole stack (or a (3K x N) x (N x 3P) product
/// with 3x the flops on mostly-zero weights).
///
/// Compacted stacks. When the capture has an object mask, pixels outside it are replaced by the
/// background anyway, so the stack can hold only the object's pixels: S stored pixels per
/// plane (the mask's non-zero pixels, in row-major order), element (i, c, j) at
/// (i * 3 + c) * S + j, with the pixel index list saying which image pixel stored pixel j is.
/// Relighting then multiplies (K x N)(N x S) per plane and scatters the frames back into full
/// images (0 outside the mask). On disk a compacted stack is stack.rla as [N, 3, S] plus its
/// pixel list pixels.rla, the [H, W] float mask (1 = stored, 0 = not).
///
/// Files (written by `stack`, read by `relight`, `evaluate`, `simulate` and the benches):
///  - stack.rla: array blob (io/image_io.h) in f32, f16 (IEEE half) or u8 codes, [N, 3, H, W]
///    for a full stack or [N, 3, S] for a compacted one; N images in light order (the
///    directions artifact's order), channels R, G, B, pixels row-major top row first. Values
///    are linear radiance in the capture's units (display-encoded images are linearised by the
///    stack stage), finite. A u8 stack keeps an 8-bit capture's codes as decoded, with the
///    table of the linear value of each code (the linearisation): its values are exactly those
///    of the f32 stack of the same images, in a quarter of the bytes.
///  - pixels.rla (compacted stacks only): f32 array [H, W], 1 where the pixel is stored, 0
///    where not; its S ones in row-major order are the stored pixels j = 0 .. S-1.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "math/image.h"

namespace relight::artifacts {

/// Read-only view of a stack (owned elsewhere: memory or a mapping).
struct StackView {
  int images = 0;
  int width = 0;
  int height = 0;
  io::DType dtype = io::DType::f32;
  const float* f32 = nullptr;          ///< when dtype == f32
  const std::uint16_t* f16 = nullptr;  ///< when dtype == f16 (IEEE half bits)
  const std::uint8_t* u8 = nullptr;    ///< when dtype == u8: the codes
  const float* code_values = nullptr;  ///< when dtype == u8: the value of each code (256)
  /// Compacted stacks: the image pixel (y * W + x) of each stored pixel, ascending,
  /// `stored` entries. nullptr for a full stack (every pixel stored).
  const std::uint32_t* pixel_index = nullptr;
  std::size_t stored = 0;  ///< stored pixels per plane (W * H for a full stack)

  /// Pixels per image (W * H), i.e. per plane of a relit frame.
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
  /// Elements of one full planar frame or image (3 W H).
  std::size_t row_elements() const { return 3 * pixels(); }
  /// True when only the pixels of pixel_index are stored.
  bool compacted() const { return pixel_index != nullptr; }
  /// Stored pixels per plane (S; W * H for a full stack).
  std::size_t stored_pixels() const { return stored; }
  /// Elements per image row of the matrix as stored (3 S).
  std::size_t stored_row_elements() const { return 3 * stored; }
  /// Bytes of the whole stack in its stored precision.
  std::size_t bytes() const { return images * stored_row_elements() * io::dtype_size(dtype); }
  /// Elements [at, at + count) of the stored matrix (element (i, c, j) at (3 i + c) S + j) as
  /// floats, whatever the precision.
  void widen(std::size_t at, std::size_t count, float* out) const;
  /// Element `at` of the stored matrix as a float.
  float value(std::size_t at) const;
};

/// A stack that owns its elements (in memory) or maps a stack file (read-only).
class Stack {
 public:
  /// An all-zero in-memory stack of `images` images of W x H in precision `dtype`. With a
  /// non-empty `pixel_index` (ascending image pixels y * W + x, each < W * H; asserted) the
  /// stack is compacted: it stores only those pixels.
  static Stack in_memory(int images, int width, int height, io::DType dtype,
                         std::vector<std::uint32_t> pixel_index = {});
  /// An all-zero in-memory u8 stack whose codes stand for `code_values` (256 finite values;
  /// asserted), filled through u8_row; pixel_index as in_memory.
  static Stack in_memory_codes(int images, int width, int height, std::vector<float> code_values,
                               std::vector<std::uint32_t> pixel_index = {});
  /// Maps a stack file written by write_stack: a full stack [N, 3, H, W], or a compacted one
  /// [N, 3, S] with `pixels` naming its pixel list (write_pixel_list). Throws UserError naming
  /// the file when the shape is neither, when a compacted stack comes without its pixel list
  /// (or a full one with one), or when the pixel list does not hold S pixels.
  static Stack map_file(const std::filesystem::path& path,
                        const std::optional<std::filesystem::path>& pixels = std::nullopt);

  /// The view of the elements.
  StackView view() const;
  /// Stores image i (linear RGB, or grey which fills all three planes; alpha is dropped) into
  /// row i, converting to the stack's precision (a compacted stack keeps its pixels only).
  /// The image must match the stack's size and the stack must be in memory (asserted).
  void set_image(int i, const Image& linear);
  /// Stores a full planar image (3 W H floats) into row i, like set_image.
  void set_planar(int i, const float* planar);
  /// Mutable row i (3S floats) of an in-memory f32 stack (asserted).
  float* f32_row(int i);
  /// Mutable row i (3S halves) of an in-memory f16 stack (asserted).
  std::uint16_t* f16_row(int i);
  /// Mutable row i (3S codes) of an in-memory u8 stack (asserted).
  std::uint8_t* u8_row(int i);
  /// The pixel list of a compacted stack (empty for a full one).
  const std::vector<std::uint32_t>& pixel_index() const { return index_; }
  /// A mapped stack: drops row i's pages from the resident set once a reader is done with
  /// them (io::MappedArray::drop_resident; the values stay readable). No-op in memory.
  void drop_resident(int i) const noexcept;

 private:
  /// An in-memory stack's size and pixel list (ascending, inside the image; asserted).
  void set_shape(int images, int width, int height, std::vector<std::uint32_t> index);
  int images_ = 0, width_ = 0, height_ = 0;
  std::size_t stored_ = 0;
  std::vector<std::uint32_t> index_;
  io::DType dtype_ = io::DType::f32;
  std::vector<float> f32_;
  std::vector<std::uint16_t> f16_;
  std::vector<std::uint8_t> u8_;
  std::vector<float> code_values_;
  std::optional<io::MappedArray> mapped_;
};

/// Packs `linear` (RGB, or grey filling all three planes; alpha dropped) into one stack row
/// (3 S values in `dtype`, S = index.size(), or every pixel when `index` is empty).
void pack_image_row(const Image& linear, const std::vector<std::uint32_t>& index, io::DType dtype,
                    void* row);

/// Image i of a stack back as an interleaved linear RGB Image (0 outside a compacted
/// stack's pixels).
Image stack_image(const StackView& stack, int i);

/// The pixels an object mask keeps (object_mask_from_image's values > 0): ascending
/// y * W + x. Throws UserError naming `source` when none is.
std::vector<std::uint32_t> object_pixels(const Image& object_mask, const std::string& source);

/// Scatters the 3S planar values of a compacted frame into a full planar frame of 3P floats
/// (only the stored pixels are written: the caller zeroes the rest once).
void scatter_planar(const StackView& stack, const float* compact, float* full);

/// Interleaved RGB image from a planar 3P row (R plane, G plane, B plane).
Image image_from_planar(const float* planar, int width, int height);

/// Writes the stack as an array blob in its own precision, a u8 stack with its table
/// (atomic): [N, 3, H, W], or [N, 3, S] for a compacted stack.
void write_stack(const std::filesystem::path& path, const Stack& stack);

/// Writes a compacted stack's pixel list as an [H, W] float mask (1 = stored) (atomic).
void write_pixel_list(const std::filesystem::path& path, const Stack& stack);

}  // namespace relight::artifacts
