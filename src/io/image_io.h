#pragma once
/// Image and array files: the only place where file formats, OpenCV and OpenEXR are seen.
///
/// Reading gives one `relight::Image` (float, interleaved, RGB(A) order, top row first) from
/// OpenEXR, PFM, Radiance .hdr (RGBE), PNG 8/16, TIFF 8/16/float, JPEG and TGA. The format is
/// detected from the file's magic bytes (the extension is only a fallback for formats without
/// one). Float formats (EXR, PFM, HDR, float TIFF) return their values unchanged. Integer
/// formats (PNG, TIFF, JPEG, TGA) return the stored code values normalised to [0, 1]
/// (v / 255 or v / 65535) and are NOT linearised: inverting the camera response or display
/// gamma is a stage's job (hdr_merge), not io's. Greyscale files give 1 channel, RGB 3, RGBA 4.
/// Camera RAW files (DNG, CR2, NEF, ARW, ... recognised by extension, io/raw.h) are decoded by
/// LibRaw into linear RGB: black and white levels and the as-shot white balance applied,
/// demosaiced, never gamma-encoded.
///
/// Every failure a user can cause (missing file, unknown format, truncated or corrupt data,
/// unsupported variant, NaN/Inf on write) throws relight::UserError whose message starts with
/// the file's path and says what is wrong, e.g. "x.hdr: truncated RLE scanline 17 of 128".
/// A read either returns a complete image or throws: never a partial image.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "math/image.h"

namespace relight::io {

/// The file formats io knows.
enum class ImageFormat { exr, pfm, hdr, png, tiff, jpeg, tga, raw };

/// Short lower-case name of a format: "exr", "pfm", "hdr", "png", "tiff", "jpeg", "tga", "raw".
std::string_view format_name(ImageFormat format);

/// What a file holds, read from its header only.
struct ImageInfo {
  int width = 0;       ///< pixels
  int height = 0;      ///< pixels
  int channels = 0;    ///< channels read_image() would return: 1, 3 or 4
  std::string format;  ///< format_name() of the detected format
  /// Bits per sample of read_coded_image's codes from the header: 8 or 16 for PNG, JPEG and
  /// integer TIFF; 0 for other formats or when the header leaves it open.
  int bits = 0;
};

/// An integer-coded image exactly as decoded (8 or 16 bits per sample, interleaved), before
/// read_image's conversion to float: for stages that convert codes through a lookup table
/// (the stack stage's linearisation) at decode speed.
struct CodedImage {
  int width = 0;
  int height = 0;
  int channels = 0;  ///< 1, 3 or 4
  int bits = 8;      ///< 8 (u8 holds the samples) or 16 (u16 does)
  /// Where R, G and B are within a pixel's samples ({0, 0, 0} for grey; alpha is ignored).
  std::array<int, 3> rgb_index{0, 1, 2};
  std::vector<std::uint8_t> u8;
  std::vector<std::uint16_t> u16;
  /// Sample c (0..channels-1) of pixel p (y * width + x) as its code.
  unsigned code(std::size_t p, int c) const {
    const std::size_t at = p * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c);
    return bits == 8 ? u8[at] : u16[at];
  }
};

/// Reads a PNG, JPEG or integer TIFF as codes, with read_image's checks (its errors name the
/// file); nullopt for any other format (EXR, HDR, PFM, TGA, float TIFF: use read_image).
std::optional<CodedImage> read_coded_image(const std::filesystem::path& path);

/// read_image's float value of every code of a `bits`-bit (8 or 16) integer image: the table
/// that turns a CodedImage into read_image's floats exactly (2^bits entries).
std::vector<float> code_values(int bits);

/// Why an image of this size cannot be decoded (more than kMaxImagePixels, or more bytes than
/// the memory available), or nullopt. read_image() checks it before decoding.
std::optional<std::string> image_size_problem(const ImageInfo& info);

/// Reads a whole image file (any format listed above) into linear float RGB(A)/grey, top row
/// first. EXR: half, float or uint channels; R,G,B[,A], luminance/chroma (Y,RY,BY) or a single
/// channel of any name; string attributes go to Image::attributes (of the other formats only
/// Radiance's EXPOSURE value is kept, see below).
/// PFM: 'PF' (RGB) and 'Pf' (grey), either byte order, rows flipped to top-first. Radiance:
/// flat or RLE (old and new) RGBE, "-Y H +X W" (or "+Y H +X W", flipped); EXPOSURE= is recorded in
/// the attributes as "hdr:exposure" but NOT applied (values are returned as stored, as HDRShop and
/// most readers do); trailing bytes after the last scanline are ignored. TGA: types 2/3/10/11,
/// 24/32-bit colour or 8-bit grey, either origin. Float files holding NaN or Inf (EXR, PFM,
/// float TIFF) are refused, naming the first such pixel. Throws UserError naming the file on
/// any error (see the file comment).
Image read_image(const std::filesystem::path& path);

/// Reads only the header and returns the size and channel count read_image() would give. Never
/// decodes pixels: EXR reads its header, PFM/HDR/TGA/PNG the first 64 KiB, JPEG and TIFF read
/// the file's bytes to walk their markers or directory (TIFF also checks that every strip lies
/// inside the file). Throws UserError naming the file when it is missing, not an image, or its
/// header is corrupt or truncated. A file whose header is fine but whose pixel data is damaged
/// may pass here: read_image() is the full check.
ImageInfo read_image_info(const std::filesystem::path& path);

/// Sample type of EXR channels on write.
enum class ExrPixelType {
  half,     ///< 16-bit float; finite values beyond +-65504 saturate to +-65504 (never Inf)
  float32,  ///< 32-bit float: values are kept exactly
};

/// Lossless EXR compression on write.
enum class ExrCodec {
  zip,       ///< zlib (OpenEXR's default level) over 16 scanlines: small for float data
  piz,       ///< wavelet + Huffman
  zip_fast,  ///< zlib level 1 over 16 scanlines: the frames' codec. On 1312x864 half frames
             ///< of a thesis-size run: 39 ms and 1.24 MB a frame, against 92 ms and 1.53 MB
             ///< for piz and 57 ms and 1.12 MB for zip (issue 16)
};

/// How write_image() encodes. Defaults keep the most precision each format has.
struct WriteOptions {
  ExrPixelType exr_pixel = ExrPixelType::float32;  ///< .exr sample type
  int png_bit_depth = 16;                          ///< .png: 8 or 16
  ExrCodec exr_codec = ExrCodec::zip;              ///< .exr compression
  int png_compression = 3;                         ///< .png: zlib level 0-9 (1 is fast)
  /// false: write the file in place without fsync (write_file_plain), for files in a stage's own
  /// output folder, which the executor flushes and commits as a whole.
  bool atomic = true;
};

/// Writes `image` in the format given by the extension of `path` (case-insensitive):
///  .exr  channels R,G,B / R,G,B,A / Y (1 channel), half or float (WriteOptions), ZIP
///        compression, Image::attributes written as string attributes;
///  .pfm  'PF' (3 channels) or 'Pf' (1 channel), little-endian, bottom-up rows as PFM requires;
///  .hdr  Radiance RGBE with new-style RLE, "-Y H +X W"; 1 channel is written as grey RGB;
///        negative values are written as 0 (RGBE cannot hold them); attributes are dropped;
///  .png  8 or 16 bit (WriteOptions), 1/3/4 channels, values clamped to [0, 1] and quantised
///        with rounding (no gamma applied: values are written as given);
///  .tif/.tiff  16-bit, 1/3/4 channels, clamped and rounded like PNG.
/// The write is atomic: the bytes are encoded in memory and written through a temporary file
/// renamed over `path` (missing folders are created). Throws UserError naming the file for an
/// unsupported extension or channel count, a NaN/Inf value (nothing is written), an empty
/// image, or an I/O failure.
void write_image(const std::filesystem::path& path, const Image& image,
                 const WriteOptions& options = {});

/// Writes a display preview of a linear image: values times 2^exposure_stops, clamped to
/// [0, 1], sRGB-encoded (IEC 61966-2-1 curve; alpha is only clamped), as an 8-bit PNG.
/// Atomic like write_image. Throws UserError naming the file for NaN/Inf values, an
/// unsupported channel count (1, 3 or 4 are accepted) or an I/O failure.
void write_display_png(const std::filesystem::path& path, const Image& linear,
                       double exposure_stops = 0.0);

/// Writes an 8-bit RGB PNG of `rgb` (width * height * 3 bytes, top row first, already display
/// encoded) at zlib level `compression` (0-9), atomically like write_image. Throws UserError
/// naming the file on an I/O failure.
void write_rgb8_png(const std::filesystem::path& path, const std::uint8_t* rgb, int width,
                    int height, int compression, bool atomic = true);

/// The sRGB transfer function (IEC 61966-2-1) from linear [0, 1] to encoded [0, 1]; inputs
/// outside [0, 1] are clamped first.
float srgb_from_linear(float linear);

// ---------------------------------------------------------------------------------------------
// Array blobs: stacks and weights (DESIGN "Artifact"). File layout, all little-endian:
//   bytes  0..7   magic "RLARRAY1"
//   bytes  8..11  dtype (u32: 1 = f32, 2 = f16, 3 = u8 codes)
//   bytes 12..15  number of dims (u32, 1..4)
//   bytes 16..47  dims (4 x u64; unused dims are 1)
//   bytes 48..55  payload size in bytes (u64)
//   bytes 56..63  reserved (0)
//   bytes 64..    payload: row-major (last dim fastest) raw elements; for u8 codes the
//                 elements are led by their table, 256 f32 values (the value each code stands
//                 for, finite), so the codes start at byte 64 + 1024
// The payload starts at offset 64 so that a memory mapping of the file gives aligned data.
// ---------------------------------------------------------------------------------------------

/// Element type of an array blob.
enum class DType : std::uint32_t {
  f32 = 1,  ///< IEEE float32
  f16 = 2,  ///< IEEE half (binary16), as produced by half_from_float()
  u8 = 3,   ///< 8-bit codes, each standing for its entry of the 256-value table they carry
};

/// Size in bytes of one element of `dtype` (4, 2 or 1; a u8 array's table is not counted).
std::size_t dtype_size(DType dtype);

/// Bytes of a u8 array's table (256 f32 values), which leads its payload.
inline constexpr std::size_t kCodeTableBytes = 256 * sizeof(float);

/// Element type and shape (1 to 4 dims, each >= 1, row-major with the last dim fastest).
struct ArrayHeader {
  DType dtype = DType::f32;
  std::vector<std::uint64_t> shape;

  /// Product of the dims (0 for an empty shape).
  std::uint64_t element_count() const;
  /// element_count() * dtype_size(dtype), plus kCodeTableBytes for u8 codes.
  std::uint64_t payload_bytes() const;
};

/// Offset of the payload in an array file (bytes).
inline constexpr std::size_t kArrayPayloadOffset = 64;

/// Writes an array blob atomically (temporary file + rename). `data` points to
/// header.payload_bytes() bytes in the host's (little-endian) order. For f32 data (and a u8
/// array's table), NaN/Inf values are refused. Throws UserError naming the file for a bad
/// shape (0 or > 4 dims, a zero dim), a NaN/Inf, or an I/O failure.
void write_array(const std::filesystem::path& path, const ArrayHeader& header, const void* data);

/// An array blob written in place (a stack decoded straight into its file): the file is made
/// at its full size under a temporary name beside `path`, its payload mapped writable (zeros
/// at first), and commit() unmaps it and renames the file onto `path`. Destroyed
/// without commit(), it removes the temporary file. Move-only. The writer must not put NaN/Inf
/// in an f32 payload (write_array refuses them; callers check what they store).
class WritableArray {
 public:
  /// Throws UserError naming `path` for a bad shape or when the file cannot be made or mapped.
  WritableArray(const std::filesystem::path& path, const ArrayHeader& header);
  ~WritableArray();
  WritableArray(const WritableArray&) = delete;
  WritableArray& operator=(const WritableArray&) = delete;
  /// The payload (header.payload_bytes() bytes, 64-byte aligned).
  void* data();
  /// Publishes the file at `path` (atomic rename). Throws UserError on failure.
  void commit();

 private:
  std::filesystem::path path_, temp_;
  void* map_ = nullptr;
  std::size_t map_size_ = 0;
  int fd_ = -1;
};

/// A read-only memory mapping of an array blob, unmapped on destruction (move-only).
class MappedArray {
 public:
  /// Maps `path` and checks its header. Throws UserError naming the file when it cannot be
  /// opened, is not an array blob (bad magic), has a bad dtype or shape, or is shorter or
  /// longer than its header says ("truncated: header says N payload bytes, file has M").
  explicit MappedArray(const std::filesystem::path& path);
  ~MappedArray();
  MappedArray(MappedArray&& other) noexcept;
  MappedArray& operator=(MappedArray&& other) noexcept;
  MappedArray(const MappedArray&) = delete;
  MappedArray& operator=(const MappedArray&) = delete;

  /// The dims, as written (1 to 4 values).
  const std::vector<std::uint64_t>& shape() const { return header_.shape; }
  /// Element type.
  DType dtype() const { return header_.dtype; }
  /// The header (dtype and shape).
  const ArrayHeader& header() const { return header_; }
  /// Number of elements.
  std::uint64_t element_count() const { return header_.element_count(); }
  /// Start of the payload (64-byte aligned within the mapping, which is page aligned).
  const void* data() const;
  /// The payload as float32; throws UserError naming the file when dtype() is not f32.
  const float* f32() const;
  /// The payload as half bits; throws UserError naming the file when dtype() is not f16.
  const std::uint16_t* f16() const;
  /// A u8 array's codes and their table (256 values); throw UserError naming the file when
  /// dtype() is not u8.
  const std::uint8_t* codes() const;
  const float* code_values() const;
  /// Elements [first, first + count) as floats, whatever the dtype (asserted in range).
  void read_floats(std::uint64_t first, std::size_t count, float* out) const;
  /// The mapped file's path.
  const std::filesystem::path& path() const { return path_; }
  /// Drops the whole pages of [begin, begin + bytes) (a range of this mapping) from the
  /// process's resident set; the file's pages stay in the page cache and fault back in on the
  /// next read (the mapping is read-only). Memory a caller has finished reading stops counting
  /// in its peak memory. Ranges outside the mapping are ignored.
  void drop_resident(const void* begin, std::size_t bytes) const noexcept;

 private:
  void release() noexcept;
  std::filesystem::path path_;
  ArrayHeader header_;
  void* map_ = nullptr;
  std::size_t map_size_ = 0;
};

/// IEEE half bits from a float, rounding to nearest even. Finite values beyond +-65504
/// saturate to +-65504 (never Inf); +-Inf stays +-Inf and NaN stays NaN (callers that must not
/// store them check first); values below the smallest half subnormal become +-0.
std::uint16_t half_from_float(float value);

/// Float from IEEE half bits (exact).
float float_from_half(std::uint16_t bits);

/// Converts `count` floats to half bits, the same bits as half_from_float() on each (F16C on
/// CPUs that have it, eight at a time).
void halves_from_floats(const float* in, std::uint16_t* out, std::size_t count);

/// Converts `count` half bits to floats, the same values as float_from_half() on each (NaN
/// stays NaN, its payload possibly quietened; F16C on CPUs that have it, eight at a time).
void floats_from_halves(const std::uint16_t* in, float* out, std::size_t count);

/// out[i] = table[in[i]] for `count` 8-bit codes (AVX2 gathers on CPUs that have them).
void floats_from_codes(const std::uint8_t* in, const float* table, float* out, std::size_t count);

}  // namespace relight::io
