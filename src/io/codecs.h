#pragma once
/// Internal to src/io: one decoder/encoder per format behind image_io.h. Every function throws
/// relight::UserError whose message starts with `name` (the file's path as given by the user).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "math/image.h"

namespace relight::io::detail {

using Bytes = std::span<const std::uint8_t>;

/// Largest image io accepts (pixels): guards allocations against corrupt headers.
inline constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 28;

/// Fails unless 0 < width, 0 < height and width * height <= kMaxPixels.
void check_dimensions(const std::string& name, long long width, long long height);

/// Fails naming the first NaN/Inf sample (pixel x, y and channel) of `image`; `action` is
/// "refusing to write" or "file holds" and starts the explanation.
void check_finite(const std::string& name, const Image& image, const char* action);

/// Flips the rows of `image` in place (bottom-up <-> top-down).
void flip_rows(Image& image);

// OpenEXR (exr.cpp). Reads go through the file (OpenEXR streams it), writes through memory.
Image read_exr(const std::filesystem::path& path);
ImageInfo exr_info(const std::filesystem::path& path);
std::string encode_exr(const std::string& name, const Image& image, ExrPixelType pixel,
                       ExrCodec codec = ExrCodec::zip);

// Array blobs (array_blob.cpp): the 64-byte header of `header` (the layout in image_io.h),
// and the shape check write_array applies (UserError naming `name`).
std::string array_header_bytes(const ArrayHeader& header);
void check_array_shape(const std::string& name, const ArrayHeader& header);

// PFM (pfm.cpp).
Image decode_pfm(const std::string& name, Bytes bytes);
ImageInfo pfm_info(const std::string& name, Bytes bytes);
std::string encode_pfm(const std::string& name, const Image& image);

// Radiance RGBE (radiance.cpp).
Image decode_hdr(const std::string& name, Bytes bytes);
ImageInfo hdr_info(const std::string& name, Bytes bytes);
std::string encode_hdr(const std::string& name, const Image& image);

// TGA (tga.cpp).
Image decode_tga(const std::string& name, Bytes bytes);
ImageInfo tga_info(const std::string& name, Bytes bytes);

// PNG, TIFF, JPEG through OpenCV, with integrity checks of our own (opencv_codecs.cpp).
Image decode_with_opencv(const std::string& name, Bytes bytes, ImageFormat format);
/// The same decoding (and checks) without the conversion to float; nullopt for float samples.
std::optional<CodedImage> decode_coded_with_opencv(const std::string& name, Bytes bytes,
                                                   ImageFormat format);
/// The float decode_with_opencv gives each code of a `bits`-bit image (see io::code_values).
std::vector<float> code_values(int bits);
ImageInfo png_info(const std::string& name, Bytes bytes);
ImageInfo jpeg_info(const std::string& name, Bytes bytes);
ImageInfo tiff_info(const std::string& name, Bytes bytes);
/// True when a TIFF's samples are IEEE floats (SampleFormat 3), false for integers.
bool tiff_float_samples(const std::string& name, Bytes bytes);
/// 16-bit (or 8-bit for PNG) integer encodings; values clamped to [0, 1] and rounded.
std::string encode_png(const std::string& name, const Image& image, int bit_depth,
                       int compression = 3);
/// An 8-bit RGB PNG of `rgb` (width * height * 3 bytes) at zlib level `compression` (0-9), the
/// frames' fast path (png_writer.cpp: every row filtered Up, zlib's run-length strategy: about
/// 1.5x faster than OpenCV's encoder at level 1 and smaller on rendered frames).
std::string encode_rgb8_png(const std::string& name, const std::uint8_t* rgb, int width,
                            int height, int compression);
std::string encode_tiff16(const std::string& name, const Image& image);

}  // namespace relight::io::detail
