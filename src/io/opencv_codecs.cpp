// PNG, TIFF and JPEG: decoded and encoded by OpenCV (imgcodecs), after structural checks of our
// own, because OpenCV may return a partially decoded image (libpng/libjpeg only warn on a
// truncated stream) and reports errors as an empty Mat without a reason. OpenCV's BGR(A) order
// is converted to RGB(A) here and never leaves this file.
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.h"
#include "io/codecs.h"

namespace relight::io::detail {
namespace {

std::uint32_t be32(Bytes b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
         (std::uint32_t{b[at + 2]} << 8) | b[at + 3];
}

constexpr std::array<std::uint32_t, 256> kCrcTable = [] {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    table[n] = c;
  }
  return table;
}();

/// The CRC-32 of PNG chunks (ISO 3309, as in zlib).
std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t crc = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i) crc = kCrcTable[(crc ^ data[i]) & 0xffu] ^ (crc >> 8);
  return crc ^ 0xffffffffu;
}

// ---- PNG -------------------------------------------------------------------------------------

/// Walks the chunks. With `complete` the whole file is checked (every chunk inside the file,
/// CRCs match, an IEND chunk); without it only up to the first IDAT (header checks).
ImageInfo check_png(const std::string& name, Bytes b, bool complete) {
  std::size_t pos = 8;
  ImageInfo info{0, 0, 0, "png"};
  bool have_header = false;
  bool transparency = false;
  int colour_type = 0;
  for (int index = 0;; ++index) {
    if (pos + 8 > b.size()) {
      if (!complete && have_header && pos == b.size()) break;  // a prefix of the file
      fail("{}: truncated PNG file: it ends at byte {} without an IEND chunk", name, b.size());
    }
    const std::uint32_t length = be32(b, pos);
    const std::string type(reinterpret_cast<const char*>(b.data()) + pos + 4, 4);
    if (length > 0x7fffffffu || !std::all_of(type.begin(), type.end(), [](char c) {
          return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
        }))
      fail("{}: corrupt PNG file: invalid chunk header at byte {}", name, pos);
    if (index == 0 && (type != "IHDR" || length != 13))
      fail("{}: corrupt PNG file: the first chunk is '{}', expected IHDR", name, type);
    if (type == "IDAT" && !complete && have_header) break;  // header checks stop here
    const std::size_t end = pos + 12 + length;
    if (end > b.size()) {
      if (!complete && have_header) break;
      fail("{}: truncated PNG file: chunk '{}' at byte {} needs {} bytes, the file ends at {}",
           name, type, pos, 12 + length, b.size());
    }
    if (crc32(b.data() + pos + 4, length + 4) != be32(b, pos + 8 + length))
      fail("{}: corrupt PNG file: CRC mismatch in chunk '{}' at byte {}", name, type, pos);
    if (type == "IHDR") {
      const std::uint32_t w = be32(b, pos + 8);
      const std::uint32_t h = be32(b, pos + 12);
      const int depth = b[pos + 16];
      colour_type = b[pos + 17];
      check_dimensions(name, w, h);
      if (depth != 1 && depth != 2 && depth != 4 && depth != 8 && depth != 16)
        fail("{}: corrupt PNG header: bit depth {}", name, depth);
      info.width = static_cast<int>(w);
      info.height = static_cast<int>(h);
      info.bits = depth == 16 ? 16 : 8;  // 1-, 2- and 4-bit samples decode to 8 bits
      have_header = true;
    } else if (type == "tRNS") {
      transparency = true;
    } else if (type == "IEND") {
      break;
    }
    pos = end;
  }
  // Channel counts as OpenCV's PNG decoder gives them with IMREAD_UNCHANGED.
  switch (colour_type) {
    case 0:
      info.channels = 1;
      break;
    case 2:
    case 3:
      info.channels = transparency ? 4 : 3;
      break;
    case 4:
    case 6:
      info.channels = 4;
      break;
    default:
      fail("{}: corrupt PNG header: colour type {}", name, colour_type);
  }
  return info;
}

// ---- JPEG ------------------------------------------------------------------------------------

/// Walks the markers to the end-of-image marker (with `complete`) or to the frame header.
ImageInfo check_jpeg(const std::string& name, Bytes b, bool complete) {
  ImageInfo info{0, 0, 0, "jpeg"};
  std::size_t pos = 2;
  for (;;) {
    if (pos >= b.size())
      fail("{}: truncated JPEG file: no end-of-image marker{}", name,
           info.width ? "" : " and no frame header");
    if (b[pos] != 0xff)
      fail("{}: corrupt JPEG file: expected a marker at byte {}, found 0x{:02x}", name, pos,
           b[pos]);
    while (pos < b.size() && b[pos] == 0xff) ++pos;  // fill bytes
    if (pos >= b.size()) continue;
    const int marker = b[pos++];
    if (marker == 0xd9) break;                                           // EOI
    if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) continue;  // no length
    if (pos + 2 > b.size()) continue;
    const std::size_t length = (std::size_t{b[pos]} << 8) | b[pos + 1];
    if (length < 2)
      fail("{}: corrupt JPEG file: marker 0x{:02x} has length {}", name, marker, length);
    if (pos + length > b.size())
      fail(
          "{}: truncated JPEG file: marker 0x{:02x} at byte {} needs {} bytes, the file ends at {}",
          name, marker, pos - 2, length, b.size());
    const bool frame =
        marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (frame) {
      if (length < 8) fail("{}: corrupt JPEG frame header", name);
      const int h = (b[pos + 3] << 8) | b[pos + 4];
      const int w = (b[pos + 5] << 8) | b[pos + 6];
      const int components = b[pos + 7];
      if (h == 0) fail("{}: unsupported JPEG: the height is given after the scan (DNL)", name);
      check_dimensions(name, w, h);
      if (components != 1 && components != 3 && components != 4)
        fail("{}: unsupported JPEG with {} components: expected 1, 3 or 4", name, components);
      info.width = w;
      info.height = h;
      info.channels = components == 1 ? 1 : 3;
      info.bits = b[pos + 2] == 8 ? 8 : 0;  // the sample precision (12-bit JPEGs left open)
      if (!complete) return info;
    }
    pos += length;
    if (marker == 0xda) {  // entropy-coded data up to the next marker that is not RSTn
      while (pos + 1 < b.size()) {
        if (b[pos] == 0xff) {
          const int next = b[pos + 1];
          if (next == 0x00 || (next >= 0xd0 && next <= 0xd7)) {
            pos += 2;
            continue;
          }
          if (next == 0xff) {
            ++pos;
            continue;
          }
          break;
        }
        ++pos;
      }
      if (pos + 1 >= b.size())
        fail("{}: truncated JPEG file: the scan data ends without an end-of-image marker", name);
    }
  }
  if (info.width == 0) fail("{}: corrupt JPEG file: no frame header before the end marker", name);
  return info;
}

// ---- TIFF ------------------------------------------------------------------------------------

struct TiffReader {
  const std::string& name;
  Bytes b;
  bool little = true;

  std::uint32_t u16(std::size_t at) const {
    need(at, 2);
    return little ? b[at] | (b[at + 1] << 8) : (b[at] << 8) | b[at + 1];
  }
  std::uint32_t u32(std::size_t at) const {
    need(at, 4);
    return little ? b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (std::uint32_t{b[at + 3]} << 24)
                  : be32(b, at);
  }
  void need(std::size_t at, std::size_t n) const {
    if (at + n > b.size() || at + n < at)
      fail("{}: truncated TIFF file: a directory entry points to byte {}, the file has {}", name,
           at + n, b.size());
  }
};

struct TiffEntry {
  std::uint32_t type = 0;
  std::uint32_t count = 0;
  std::size_t value_at = 0;  ///< where the values are (inline or at the offset)
};

ImageInfo check_tiff(const std::string& name, Bytes b, bool* float_samples = nullptr) {
  if (b.size() < 8) fail("{}: truncated TIFF file: {} bytes, the header needs 8", name, b.size());
  TiffReader r{name, b, b[0] == 'I'};
  const std::uint32_t ifd = r.u32(4);
  const std::uint32_t entries = r.u16(ifd);
  std::map<std::uint32_t, TiffEntry> tags;
  for (std::uint32_t i = 0; i < entries; ++i) {
    const std::size_t at = ifd + 2 + 12 * static_cast<std::size_t>(i);
    TiffEntry e;
    const std::uint32_t tag = r.u16(at);
    e.type = r.u16(at + 2);
    e.count = r.u32(at + 4);
    const std::size_t size = e.type == 3 ? 2 : e.type == 4 ? 4 : e.type == 1 ? 1 : 0;
    e.value_at = size && std::size_t{e.count} * size <= 4 ? at + 8 : r.u32(at + 8);
    tags[tag] = e;
  }
  auto value = [&](const TiffEntry& e, std::uint32_t i) -> std::uint64_t {
    if (e.type == 3) return r.u16(e.value_at + 2 * std::size_t{i});
    if (e.type == 4) return r.u32(e.value_at + 4 * std::size_t{i});
    if (e.type == 1) {
      r.need(e.value_at + i, 1);
      return b[e.value_at + i];
    }
    fail("{}: corrupt TIFF file: unexpected field type {}", name, e.type);
  };
  auto scalar = [&](std::uint32_t tag, std::uint64_t fallback) -> std::uint64_t {
    const auto it = tags.find(tag);
    return it == tags.end() || it->second.count == 0 ? fallback : value(it->second, 0);
  };
  if (!tags.count(256) || !tags.count(257))
    fail("{}: corrupt TIFF file: no image width/length in the first directory", name);
  const auto width = static_cast<long long>(scalar(256, 0));
  const auto height = static_cast<long long>(scalar(257, 0));
  check_dimensions(name, width, height);
  const std::uint64_t samples = scalar(277, 1);
  const std::uint64_t photometric = scalar(262, 1);
  // SampleFormat (tag 339): 3 is IEEE float; 1 (the default) and 2 are integers.
  if (float_samples) *float_samples = scalar(339, 1) == 3;
  ImageInfo info{static_cast<int>(width), static_cast<int>(height), 0, "tiff"};
  const std::uint64_t bits = scalar(258, 1);
  if (scalar(339, 1) != 3 && (bits == 8 || bits == 16)) info.bits = static_cast<int>(bits);
  if (photometric == 3)
    info.channels = 3;  // palette
  else if (samples == 1 || samples == 3 || samples == 4)
    info.channels = static_cast<int>(samples);
  else
    fail("{}: unsupported TIFF with {} samples per pixel: expected 1, 3 or 4", name, samples);
  // Every strip (or tile) must lie inside the file: libtiff would otherwise only warn.
  const bool tiled = tags.count(324) != 0;
  const auto offsets = tags.find(tiled ? 324 : 273);
  const auto counts = tags.find(tiled ? 325 : 279);
  if (offsets == tags.end() || counts == tags.end())
    fail("{}: corrupt TIFF file: no {} offsets or byte counts", name, tiled ? "tile" : "strip");
  if (offsets->second.count != counts->second.count)
    fail("{}: corrupt TIFF file: {} {} offsets but {} byte counts", name, offsets->second.count,
         tiled ? "tile" : "strip", counts->second.count);
  for (std::uint32_t i = 0; i < offsets->second.count; ++i) {
    const std::uint64_t start = value(offsets->second, i);
    const std::uint64_t size = value(counts->second, i);
    if (start + size > b.size())
      fail("{}: truncated TIFF file: {} {} of {} needs bytes up to {}, the file has {}", name,
           tiled ? "tile" : "strip", i + 1, offsets->second.count, start + size, b.size());
  }
  return info;
}

// ---- OpenCV ----------------------------------------------------------------------------------

cv::Mat rgb_order(const cv::Mat& m) {
  cv::Mat out;
  if (m.channels() == 3)
    cv::cvtColor(m, out, cv::COLOR_BGR2RGB);
  else if (m.channels() == 4)
    cv::cvtColor(m, out, cv::COLOR_BGRA2RGBA);
  else
    out = m;
  return out;
}

}  // namespace

ImageInfo png_info(const std::string& name, Bytes bytes) { return check_png(name, bytes, false); }
ImageInfo jpeg_info(const std::string& name, Bytes bytes) { return check_jpeg(name, bytes, false); }
ImageInfo tiff_info(const std::string& name, Bytes bytes) { return check_tiff(name, bytes); }
bool tiff_float_samples(const std::string& name, Bytes bytes) {
  bool f = false;
  check_tiff(name, bytes, &f);
  return f;
}

namespace {

/// The checked OpenCV decoding of PNG, JPEG or TIFF data (channel order B,G,R(,A) or grey)
/// and the factor read_image applies to its samples.
cv::Mat decode_checked(const std::string& name, Bytes bytes, ImageFormat format, double& scale) {
  ImageInfo info;
  if (format == ImageFormat::png)
    info = check_png(name, bytes, true);
  else if (format == ImageFormat::jpeg)
    info = check_jpeg(name, bytes, true);
  else
    info = check_tiff(name, bytes);
  cv::Mat decoded;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U,
                         const_cast<std::uint8_t*>(bytes.data()));
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    fail("{}: cannot decode {} data: {}", name, format_name(format), e.what());
  }
  if (decoded.empty())
    fail("{}: cannot decode {} data (corrupt or unsupported variant)", name, format_name(format));
  if (decoded.cols != info.width || decoded.rows != info.height)
    fail("{}: decoded {} x {} pixels, the header says {} x {}", name, decoded.cols, decoded.rows,
         info.width, info.height);
  const int channels = decoded.channels();
  if (channels != 1 && channels != 3 && channels != 4)
    fail("{}: unsupported {} with {} channels: expected 1, 3 or 4", name, format_name(format),
         channels);
  // read_image_info promises read_image's channel count: a header that contradicts its data
  // (e.g. a TIFF saying 1 sample per pixel and RGB photometric) is corrupt.
  if (channels != info.channels)
    fail("{}: corrupt {} header: it says {} channels, the data decodes to {}", name,
         format_name(format), info.channels, channels);
  switch (decoded.depth()) {
    case CV_8U:
      scale = 1.0 / 255.0;
      break;
    case CV_16U:
      scale = 1.0 / 65535.0;
      break;
    case CV_32F:
      scale = 1.0;
      break;
    default:
      fail(
          "{}: unsupported {} sample type (OpenCV depth {}): expected 8/16-bit integer or "
          "32-bit float",
          name, format_name(format), decoded.depth());
  }
  return decoded;
}

}  // namespace

Image decode_with_opencv(const std::string& name, Bytes bytes, ImageFormat format) {
  double scale = 1.0;
  const cv::Mat rgb = rgb_order(decode_checked(name, bytes, format, scale));
  Image image(rgb.cols, rgb.rows, rgb.channels());
  cv::Mat target(rgb.rows, rgb.cols, CV_MAKETYPE(CV_32F, rgb.channels()), image.data.data());
  rgb.convertTo(target, CV_MAKETYPE(CV_32F, rgb.channels()), scale);
  return image;
}

std::optional<CodedImage> decode_coded_with_opencv(const std::string& name, Bytes bytes,
                                                   ImageFormat format) {
  double scale = 1.0;
  const cv::Mat m = decode_checked(name, bytes, format, scale);
  if (m.depth() != CV_8U && m.depth() != CV_16U) return std::nullopt;
  CodedImage c;
  c.width = m.cols;
  c.height = m.rows;
  c.channels = m.channels();
  c.bits = m.depth() == CV_8U ? 8 : 16;
  // OpenCV decodes B, G, R(, A); a grey image's one sample is R, G and B.
  c.rgb_index = c.channels >= 3 ? std::array<int, 3>{2, 1, 0} : std::array<int, 3>{0, 0, 0};
  const std::size_t n = static_cast<std::size_t>(m.cols) * m.rows * c.channels;
  const cv::Mat dense = m.isContinuous() ? m : m.clone();
  if (c.bits == 8)
    c.u8.assign(dense.ptr<std::uint8_t>(), dense.ptr<std::uint8_t>() + n);
  else
    c.u16.assign(dense.ptr<std::uint16_t>(), dense.ptr<std::uint16_t>() + n);
  return c;
}

std::vector<float> code_values(int bits) {
  const int n = bits == 8 ? 256 : 65536;
  cv::Mat codes(1, n, bits == 8 ? CV_8U : CV_16U);
  for (int v = 0; v < n; ++v) {
    if (bits == 8)
      codes.at<std::uint8_t>(0, v) = static_cast<std::uint8_t>(v);
    else
      codes.at<std::uint16_t>(0, v) = static_cast<std::uint16_t>(v);
  }
  std::vector<float> out(static_cast<std::size_t>(n));
  cv::Mat target(1, n, CV_32F, out.data());
  // The very conversion decode_with_opencv applies, so a table lookup gives read_image's value.
  codes.convertTo(target, CV_32F, bits == 8 ? 1.0 / 255.0 : 1.0 / 65535.0);
  return out;
}

namespace {

std::string encode_integer(const std::string& name, const Image& image, int bit_depth,
                           const char* extension, const std::vector<int>& params) {
  const int type = CV_MAKETYPE(bit_depth == 8 ? CV_8U : CV_16U, image.channels);
  const double max = bit_depth == 8 ? 255.0 : 65535.0;
  cv::Mat m(image.height, image.width, type);
  const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
  for (int y = 0; y < image.height; ++y) {
    const float* src = image.data.data() + static_cast<std::size_t>(y) * row;
    for (std::size_t i = 0; i < row; ++i) {
      const double v = std::lround(std::clamp(static_cast<double>(src[i]), 0.0, 1.0) * max);
      if (bit_depth == 8)
        m.ptr<std::uint8_t>(y)[i] = static_cast<std::uint8_t>(v);
      else
        m.ptr<std::uint16_t>(y)[i] = static_cast<std::uint16_t>(v);
    }
  }
  cv::Mat bgr;
  if (image.channels == 3)
    cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  else if (image.channels == 4)
    cv::cvtColor(m, bgr, cv::COLOR_RGBA2BGRA);
  else
    bgr = m;
  std::vector<std::uint8_t> out;
  try {
    if (!cv::imencode(extension, bgr, out, params))
      fail("{}: OpenCV could not encode the image as {}", name, extension);
  } catch (const cv::Exception& e) {
    fail("{}: cannot encode the image as {}: {}", name, extension, e.what());
  }
  return {out.begin(), out.end()};
}

}  // namespace

std::string encode_png(const std::string& name, const Image& image, int bit_depth,
                       int compression) {
  return encode_integer(name, image, bit_depth, ".png",
                        {cv::IMWRITE_PNG_COMPRESSION, compression});
}

std::string encode_tiff16(const std::string& name, const Image& image) {
  return encode_integer(name, image, 16, ".tiff", {});
}

}  // namespace relight::io::detail
