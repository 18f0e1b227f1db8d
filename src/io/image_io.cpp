#include "io/image_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>

#include "base/error.h"
#include "base/files.h"
#include "io/codecs.h"
#include "io/input_file.h"
#include "io/raw.h"

namespace relight::io {
namespace detail {

void check_dimensions(const std::string& name, long long width, long long height) {
  if (width <= 0 || height <= 0) fail("{}: invalid image size {} x {}", name, width, height);
  if (static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > kMaxPixels)
    fail("{}: image size {} x {} exceeds the limit of {} pixels", name, width, height, kMaxPixels);
}

void check_finite(const std::string& name, const Image& image, const char* action) {
  for (std::size_t i = 0; i < image.data.size(); ++i) {
    const float v = image.data[i];
    if (std::isfinite(v)) continue;
    const std::size_t pixel = i / static_cast<std::size_t>(image.channels);
    fail("{}: {} {} at pixel ({}, {}) channel {}", name, action, std::isnan(v) ? "NaN" : "Inf",
         pixel % static_cast<std::size_t>(image.width),
         pixel / static_cast<std::size_t>(image.width),
         i % static_cast<std::size_t>(image.channels));
  }
}

void flip_rows(Image& image) {
  const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
  for (int y = 0; y < image.height / 2; ++y) {
    float* a = image.data.data() + static_cast<std::size_t>(y) * row;
    float* b = image.data.data() + static_cast<std::size_t>(image.height - 1 - y) * row;
    std::swap_ranges(a, a + row, b);
  }
}

}  // namespace detail

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string hex_prefix(detail::Bytes bytes) {
  std::string out;
  for (std::size_t i = 0; i < std::min<std::size_t>(bytes.size(), 4); ++i)
    out += fmt::format("{}{:02x}", i ? " " : "", bytes[i]);
  return out;
}

bool starts_with(detail::Bytes bytes, std::string_view magic) {
  return bytes.size() >= magic.size() && std::memcmp(bytes.data(), magic.data(), magic.size()) == 0;
}

/// Format from the magic bytes, then from the extension for formats without a magic number
/// (TGA) or whose header may start with other lines (Radiance).
ImageFormat detect_format(const std::string& name, const std::filesystem::path& path,
                          detail::Bytes head) {
  if (head.empty()) fail("{}: empty file, expected an image", name);
  // DNG, CR2, NEF and ARW start like TIFF: a RAW extension decides first.
  if (is_raw_file(path)) return ImageFormat::raw;
  if (starts_with(head, "\x76\x2f\x31\x01")) return ImageFormat::exr;
  if (starts_with(head, "\x89PNG\r\n\x1a\n")) return ImageFormat::png;
  if (starts_with(head, "\xff\xd8\xff")) return ImageFormat::jpeg;
  if (starts_with(head, std::string_view("II*\0", 4)) ||
      starts_with(head, std::string_view("MM\0*", 4)))
    return ImageFormat::tiff;
  if (head.size() >= 3 && head[0] == 'P' && (head[1] == 'F' || head[1] == 'f') &&
      std::isspace(head[2]))
    return ImageFormat::pfm;
  if (starts_with(head, "#?")) return ImageFormat::hdr;
  const std::string ext = lower_extension(path);
  if (ext == ".hdr" || ext == ".pic" || ext == ".rgbe") return ImageFormat::hdr;
  if (ext == ".tga" || ext == ".tpic") return ImageFormat::tga;
  fail(
      "{}: not a supported image file (expected OpenEXR, PFM, Radiance HDR, PNG, TIFF, JPEG or "
      "TGA; the file starts with bytes {})",
      name, hex_prefix(head));
}

std::vector<std::uint8_t> read_prefix(const std::filesystem::path& path, std::size_t count) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open file: {}", path.string(), std::strerror(errno));
  std::vector<std::uint8_t> bytes(count);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(count));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

/// Shape and value checks shared by every writer: nothing is written unless they pass.
void check_writable(const std::string& name, const Image& image) {
  if (image.width <= 0 || image.height <= 0 || image.data.empty())
    fail("{}: refusing to write an empty image ({} x {})", name, image.width, image.height);
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    fail("{}: cannot write an image with {} channels: expected 1, 3 or 4", name, image.channels);
  if (image.data.size() != image.pixel_count() * static_cast<std::size_t>(image.channels))
    fail("{}: image data holds {} values, expected {} x {} x {}", name, image.data.size(),
         image.width, image.height, image.channels);
  detail::check_finite(name, image, "refusing to write");
}

}  // namespace

std::string_view format_name(ImageFormat format) {
  switch (format) {
    case ImageFormat::exr:
      return "exr";
    case ImageFormat::pfm:
      return "pfm";
    case ImageFormat::hdr:
      return "hdr";
    case ImageFormat::png:
      return "png";
    case ImageFormat::tiff:
      return "tiff";
    case ImageFormat::jpeg:
      return "jpeg";
    case ImageFormat::tga:
      return "tga";
    case ImageFormat::raw:
      return "raw";
  }
  return "unknown";
}

std::optional<std::string> image_size_problem(const ImageInfo& info) {
  const std::uint64_t pixels =
      static_cast<std::uint64_t>(info.width) * static_cast<std::uint64_t>(info.height);
  if (pixels > kMaxImagePixels)
    return fmt::format("is {}x{} ({} pixels), more than the limit of {} pixels", info.width,
                       info.height, pixels, kMaxImagePixels);
  const double bytes = static_cast<double>(pixels) * std::max(info.channels, 1) * sizeof(float);
  if (auto avail = available_memory_bytes(); avail && bytes > static_cast<double>(*avail))
    return fmt::format("is {}x{}: decoding it needs {}, more than the {} of memory available",
                       info.width, info.height, bytes_text(bytes),
                       bytes_text(static_cast<double>(*avail)));
  return std::nullopt;
}

std::vector<float> code_values(int bits) { return detail::code_values(bits); }

std::optional<CodedImage> read_coded_image(const std::filesystem::path& path) {
  const std::string name = path.string();
  const ImageInfo info = read_image_info(path);
  if (auto why = image_size_problem(info)) fail("{}: {}", name, *why);
  const ImageFormat format = detect_format(name, path, read_prefix(path, 16));
  if (format != ImageFormat::png && format != ImageFormat::jpeg && format != ImageFormat::tiff)
    return std::nullopt;
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return detail::decode_coded_with_opencv(name, bytes, format);
}

Image read_image(const std::filesystem::path& path) {
  const std::string name = path.string();
  // The header first: an image too large to hold is refused before any pixel is decoded.
  const ImageInfo info = read_image_info(path);
  if (auto why = image_size_problem(info)) fail("{}: {}", name, *why);
  const ImageFormat format = detect_format(name, path, read_prefix(path, 16));
  Image image;
  if (format == ImageFormat::exr) {
    image = detail::read_exr(path);
  } else if (format == ImageFormat::raw) {
    image = read_raw(path);
  } else {
    const std::vector<std::uint8_t> bytes = read_file_bytes(path);
    switch (format) {
      case ImageFormat::pfm:
        image = detail::decode_pfm(name, bytes);
        break;
      case ImageFormat::hdr:
        image = detail::decode_hdr(name, bytes);
        break;
      case ImageFormat::tga:
        image = detail::decode_tga(name, bytes);
        break;
      default:
        image = detail::decode_with_opencv(name, bytes, format);
        break;
    }
  }
  if (format == ImageFormat::exr || format == ImageFormat::pfm || format == ImageFormat::tiff)
    detail::check_finite(name, image, "file holds");
  return image;
}

ImageInfo read_image_info(const std::filesystem::path& path) {
  const std::string name = path.string();
  require_input_file(path, "an image file");
  // Text headers and fixed headers fit in the first 64 KiB; JPEG markers and TIFF directories
  // may sit anywhere, so those read the bytes (without decoding pixels).
  const std::vector<std::uint8_t> head = read_prefix(path, 65536);
  const ImageFormat format = detect_format(name, path, head);
  switch (format) {
    case ImageFormat::exr:
      return detail::exr_info(path);
    case ImageFormat::pfm:
      return detail::pfm_info(name, head);
    case ImageFormat::hdr:
      return detail::hdr_info(name, head);
    case ImageFormat::tga:
      return detail::tga_info(name, head);
    case ImageFormat::png:
      return detail::png_info(name, head);
    case ImageFormat::jpeg:
      return detail::jpeg_info(name, read_file_bytes(path));
    case ImageFormat::tiff:
      return detail::tiff_info(name, read_file_bytes(path));
    case ImageFormat::raw: {
      const RawMetadata m = read_raw_metadata(path);
      return {m.width, m.height, 3, "raw"};
    }
  }
  fail("{}: unsupported image format", name);
}

void write_image(const std::filesystem::path& path, const Image& image,
                 const WriteOptions& options) {
  const std::string name = path.string();
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".pfm" && ext != ".hdr" && ext != ".png" && ext != ".tif" &&
      ext != ".tiff")
    fail(
        "{}: cannot write images with extension '{}': expected .exr, .pfm, .hdr, .png, .tif or "
        ".tiff",
        name, ext);
  check_writable(name, image);
  std::string bytes;
  if (ext == ".exr") {
    bytes = detail::encode_exr(name, image, options.exr_pixel, options.exr_codec);
  } else if (ext == ".pfm") {
    bytes = detail::encode_pfm(name, image);
  } else if (ext == ".hdr") {
    bytes = detail::encode_hdr(name, image);
  } else if (ext == ".png") {
    if (options.png_bit_depth != 8 && options.png_bit_depth != 16)
      fail("{}: PNG bit depth must be 8 or 16, got {}", name, options.png_bit_depth);
    if (options.png_compression < 0 || options.png_compression > 9)
      fail("{}: PNG compression level must be 0-9, got {}", name, options.png_compression);
    bytes = detail::encode_png(name, image, options.png_bit_depth, options.png_compression);
  } else {
    bytes = detail::encode_tiff16(name, image);
  }
  if (options.atomic)
    write_file_atomic(path, bytes);
  else
    write_file_plain(path, bytes);
}

void write_rgb8_png(const std::filesystem::path& path, const std::uint8_t* rgb, int width,
                    int height, int compression, bool atomic) {
  const std::string bytes =
      detail::encode_rgb8_png(path.string(), rgb, width, height, std::clamp(compression, 0, 9));
  if (atomic)
    write_file_atomic(path, bytes);
  else
    write_file_plain(path, bytes);
}

float srgb_from_linear(float linear) {
  const float v = std::clamp(linear, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

void write_display_png(const std::filesystem::path& path, const Image& linear,
                       double exposure_stops) {
  const std::string name = path.string();
  if (!std::isfinite(exposure_stops))
    fail("{}: exposure must be a finite number of stops, got {}", name, exposure_stops);
  check_writable(name, linear);
  const float scale = static_cast<float>(std::exp2(exposure_stops));
  Image display = linear;
  display.attributes.clear();
  for (std::size_t i = 0; i < display.data.size(); ++i) {
    const bool alpha = linear.channels == 4 && i % 4 == 3;
    display.data[i] =
        alpha ? std::clamp(linear.data[i], 0.0f, 1.0f) : srgb_from_linear(linear.data[i] * scale);
  }
  write_file_atomic(path, detail::encode_png(name, display, 8));
}

}  // namespace relight::io
