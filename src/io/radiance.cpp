// Radiance RGBE (.hdr/.pic). Header: text lines up to an empty line (a "#?RADIANCE"/"#?RGBE"
// line, FORMAT=, EXPOSURE=, VIEW=, comments, ... in any order), then the resolution line, then
// one scanline per row: flat RGBE pixels, old-style RLE (1,1,1,count repeats), or new-style RLE
// (2,2,hi,lo then four run-length coded component planes).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>

#include "base/error.h"
#include "io/codecs.h"

namespace relight::io::detail {
namespace {

struct HdrHeader {
  long long width = 0;
  long long height = 0;
  bool bottom_up = false;  ///< "+Y H +X W": rows stored bottom to top
  std::size_t data_offset = 0;
  std::map<std::string, std::string> attributes;
};

bool parse_count(std::string_view token, long long& value) {
  const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  return !token.empty() && r.ec == std::errc() && r.ptr == token.data() + token.size();
}

HdrHeader parse_header(const std::string& name, Bytes bytes) {
  HdrHeader h;
  std::size_t pos = 0;
  bool magic = false;
  bool format_line = false;
  auto next_line = [&](std::string& line) {
    const std::size_t start = pos;
    while (pos < bytes.size() && bytes[pos] != '\n') {
      if (pos - start > 4096) fail("{}: corrupt Radiance header: a header line is too long", name);
      ++pos;
    }
    if (pos >= bytes.size()) return false;
    line.assign(reinterpret_cast<const char*>(bytes.data()) + start, pos - start);
    ++pos;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  std::string line;
  for (;;) {
    if (!next_line(line))
      fail("{}: truncated Radiance header: no empty line before the resolution line", name);
    if (line.empty()) break;
    if (line.rfind("#?", 0) == 0) {
      magic = true;
    } else if (line.rfind("FORMAT=", 0) == 0) {
      format_line = true;
      const std::string format = line.substr(7);
      if (format != "32-bit_rle_rgbe")
        fail("{}: unsupported Radiance pixel format '{}': only 32-bit_rle_rgbe is read", name,
             format);
    } else if (line.rfind("EXPOSURE=", 0) == 0) {
      // Recorded, not applied (see image_io.h). Several EXPOSURE lines multiply in Radiance.
      auto& e = h.attributes["hdr:exposure"];
      e = e.empty() ? line.substr(9) : e + " " + line.substr(9);
    }
  }
  if (!magic && !format_line)
    fail("{}: not a Radiance file: the header has neither a '#?RADIANCE' line nor FORMAT=", name);
  if (!next_line(line)) fail("{}: truncated Radiance header: no resolution line", name);
  std::istringstream words(line);
  std::string ay, sh, ax, sw, extra;
  words >> ay >> sh >> ax >> sw >> extra;
  long long height = 0;
  long long width = 0;
  if (!parse_count(sh, height) || !parse_count(sw, width) || !extra.empty() ||
      (ay != "-Y" && ay != "+Y" && ay != "-X" && ay != "+X") ||
      (ax != "-Y" && ax != "+Y" && ax != "-X" && ax != "+X"))
    fail("{}: corrupt Radiance resolution line '{}': expected '-Y <height> +X <width>'", name,
         line);
  if (ay == "+Y" && ax == "+X") {
    h.bottom_up = true;
  } else if (!(ay == "-Y" && ax == "+X")) {
    fail("{}: unsupported Radiance orientation '{}': only '-Y H +X W' and '+Y H +X W' are read",
         name, line);
  }
  check_dimensions(name, width, height);
  h.width = width;
  h.height = height;
  h.data_offset = pos;
  return h;
}

/// Value of mantissa 1 for each exponent byte: 2^(e - 136), and 0 for e = 0 (black).
/// Mantissas are not offset by 0.5 (as stb_image and OpenCV decode, unlike Radiance's own
/// colr_color), so a stored 0 stays 0.
std::array<float, 256> exponent_scales() {
  std::array<float, 256> scale{};
  for (int e = 1; e < 256; ++e) scale[static_cast<std::size_t>(e)] = std::ldexp(1.0f, e - 136);
  return scale;
}

}  // namespace

ImageInfo hdr_info(const std::string& name, Bytes bytes) {
  const HdrHeader h = parse_header(name, bytes);
  return {static_cast<int>(h.width), static_cast<int>(h.height), 3, "hdr"};
}

Image decode_hdr(const std::string& name, Bytes bytes) {
  HdrHeader h = parse_header(name, bytes);
  const int width = static_cast<int>(h.width);
  const int height = static_cast<int>(h.height);
  std::size_t pos = h.data_offset;
  const std::size_t end = bytes.size();
  // A header of a few bytes can claim 2^28 pixels: every scanline takes at least 4 bytes, and
  // the image grows one decoded row at a time (in file order, flipped at the end), so a
  // truncated or corrupt file fails before more than its decodable rows are allocated.
  if ((end - std::min(end, pos)) / 4 < static_cast<std::size_t>(height))
    fail("{}: truncated Radiance file: {} scanlines need at least {} bytes, found {}", name, height,
         4 * static_cast<std::size_t>(height), end - std::min(end, pos));
  Image image;
  image.width = width;
  image.height = height;
  image.channels = 3;
  image.attributes = std::move(h.attributes);
  const std::size_t row_floats = static_cast<std::size_t>(width) * 3;
  std::vector<std::uint8_t> rgbe(static_cast<std::size_t>(width) * 4);
  const std::array<float, 256> scale_of_exponent = exponent_scales();
  for (int y = 0; y < height; ++y) {
    auto truncated = [&](const char* kind) {
      fail("{}: truncated {} scanline {} of {}", name, kind, y + 1, height);
    };
    const bool new_rle = width >= 8 && width < 0x8000 && pos + 4 <= end && bytes[pos] == 2 &&
                         bytes[pos + 1] == 2 && (bytes[pos + 2] & 0x80) == 0;
    if (new_rle) {
      const int line_width = (bytes[pos + 2] << 8) | bytes[pos + 3];
      if (line_width != width)
        fail("{}: corrupt RLE scanline {} of {}: its width is {}, expected {}", name, y + 1, height,
             line_width, width);
      pos += 4;
      for (int c = 0; c < 4; ++c) {
        int x = 0;
        while (x < width) {
          if (pos >= end) truncated("RLE");
          int count = bytes[pos++];
          if (count > 128) {
            count -= 128;
            if (x + count > width)
              fail("{}: corrupt RLE scanline {} of {}: a run overflows the row", name, y + 1,
                   height);
            if (pos >= end) truncated("RLE");
            const std::uint8_t value = bytes[pos++];
            for (int i = 0; i < count; ++i) rgbe[static_cast<std::size_t>(x++) * 4 + c] = value;
          } else {
            if (count == 0 || x + count > width)
              fail("{}: corrupt RLE scanline {} of {}: a literal run {}", name, y + 1, height,
                   count == 0 ? "has length 0" : "overflows the row");
            if (pos + static_cast<std::size_t>(count) > end) truncated("RLE");
            for (int i = 0; i < count; ++i)
              rgbe[static_cast<std::size_t>(x++) * 4 + c] = bytes[pos++];
          }
        }
      }
    } else {
      // Flat pixels, possibly with old-style runs (1,1,1,n) repeating the previous pixel.
      int x = 0;
      int shift = 0;
      while (x < width) {
        if (pos + 4 > end) truncated("flat");
        const std::uint8_t* p = bytes.data() + pos;
        pos += 4;
        if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
          if (x == 0)
            fail("{}: corrupt scanline {} of {}: a run-length code before any pixel", name, y + 1,
                 height);
          const long long count = static_cast<long long>(p[3]) << shift;
          if (x + count > width)
            fail("{}: corrupt scanline {} of {}: a run overflows the row", name, y + 1, height);
          for (long long i = 0; i < count; ++i, ++x)
            std::copy_n(&rgbe[static_cast<std::size_t>(x - 1) * 4], 4,
                        &rgbe[static_cast<std::size_t>(x) * 4]);
          shift += 8;
          if (shift > 24) shift = 24;
        } else {
          std::copy_n(p, 4, &rgbe[static_cast<std::size_t>(x) * 4]);
          ++x;
          shift = 0;
        }
      }
    }
    image.data.resize(image.data.size() + row_floats);
    float* dst = image.data.data() + static_cast<std::size_t>(y) * row_floats;
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* p = &rgbe[static_cast<std::size_t>(x) * 4];
      const float f = scale_of_exponent[p[3]];
      for (int c = 0; c < 3; ++c) dst[x * 3 + c] = static_cast<float>(p[c]) * f;
    }
  }
  if (h.bottom_up) flip_rows(image);
  // Bytes after the last scanline (some writers add a newline) are ignored.
  return image;
}

namespace {

/// RGBE of one pixel, rounding the mantissas to nearest; negative values become 0.
void rgbe_from_rgb(const float* rgb, std::uint8_t* out) {
  const float r = std::max(rgb[0], 0.0f);
  const float g = std::max(rgb[1], 0.0f);
  const float b = std::max(rgb[2], 0.0f);
  const float m = std::max({r, g, b});
  if (m < 1e-32f) {
    out[0] = out[1] = out[2] = out[3] = 0;
    return;
  }
  int e = 0;
  std::frexp(m, &e);  // m = f * 2^e with f in [0.5, 1)
  float scale = std::ldexp(1.0f, 8 - e);
  if (std::lround(m * scale) > 255) {
    ++e;
    scale = std::ldexp(1.0f, 8 - e);
  }
  e = std::min(e, 127);
  out[0] = static_cast<std::uint8_t>(std::min(255L, std::lround(r * scale)));
  out[1] = static_cast<std::uint8_t>(std::min(255L, std::lround(g * scale)));
  out[2] = static_cast<std::uint8_t>(std::min(255L, std::lround(b * scale)));
  out[3] = static_cast<std::uint8_t>(e + 128);
}

/// New-style RLE of one component plane (runs of >= 4 equal bytes, literals of <= 128).
void encode_plane(const std::uint8_t* data, int width, std::string& out) {
  int x = 0;
  while (x < width) {
    // Find the next run of at least 4 equal values.
    int run_start = x;
    int run_length = 0;
    while (run_start < width) {
      run_length = 1;
      while (run_start + run_length < width && run_length < 127 &&
             data[run_start + run_length] == data[run_start])
        ++run_length;
      if (run_length >= 4) break;
      run_start += run_length;
    }
    if (run_start >= width) run_length = 0;
    while (x < run_start) {  // literals before the run
      const int count = std::min(128, run_start - x);
      out.push_back(static_cast<char>(count));
      out.append(reinterpret_cast<const char*>(data + x), static_cast<std::size_t>(count));
      x += count;
    }
    if (run_length >= 4) {
      out.push_back(static_cast<char>(128 + run_length));
      out.push_back(static_cast<char>(data[run_start]));
      x += run_length;
    }
  }
}

}  // namespace

std::string encode_hdr(const std::string& name, const Image& image) {
  if (image.channels != 1 && image.channels != 3)
    fail("{}: Radiance HDR holds RGB (3 channels) or grey (1), the image has {}", name,
         image.channels);
  std::string out =
      fmt::format("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {} +X {}\n", image.height, image.width);
  const int width = image.width;
  std::vector<std::uint8_t> rgbe(static_cast<std::size_t>(width) * 4);
  std::vector<std::uint8_t> plane(static_cast<std::size_t>(width));
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float* p = image.pixel(x, y);
      const float rgb[3] = {p[0], image.channels == 3 ? p[1] : p[0],
                            image.channels == 3 ? p[2] : p[0]};
      rgbe_from_rgb(rgb, &rgbe[static_cast<std::size_t>(x) * 4]);
    }
    if (width < 8 || width >= 0x8000) {  // RLE is not defined for these widths: flat
      out.append(reinterpret_cast<const char*>(rgbe.data()), rgbe.size());
      continue;
    }
    out.push_back(2);
    out.push_back(2);
    out.push_back(static_cast<char>(width >> 8));
    out.push_back(static_cast<char>(width & 0xff));
    for (int c = 0; c < 4; ++c) {
      for (int x = 0; x < width; ++x) plane[static_cast<std::size_t>(x)] = rgbe[x * 4 + c];
      encode_plane(plane.data(), width, out);
    }
  }
  return out;
}

}  // namespace relight::io::detail
