// Portable float map: "PF" (RGB) or "Pf" (grey), width, height, scale (negative = little-endian),
// one whitespace byte, then float32 rows from the bottom of the image to the top.
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>

#include "base/error.h"
#include "io/codecs.h"

namespace relight::io::detail {
namespace {

struct PfmHeader {
  int channels = 0;
  long long width = 0;
  long long height = 0;
  bool little_endian = true;
  std::size_t data_offset = 0;
};

/// Next whitespace-separated token starting at `pos`; `pos` ends on the byte after it.
std::string_view next_token(Bytes bytes, std::size_t& pos) {
  while (pos < bytes.size() && std::isspace(bytes[pos])) ++pos;
  const std::size_t start = pos;
  while (pos < bytes.size() && !std::isspace(bytes[pos]) && pos - start < 64) ++pos;
  return {reinterpret_cast<const char*>(bytes.data()) + start, pos - start};
}

PfmHeader parse_header(const std::string& name, Bytes bytes) {
  PfmHeader h;
  std::size_t pos = 0;
  const std::string_view magic = next_token(bytes, pos);
  if (magic == "PF") {
    h.channels = 3;
  } else if (magic == "Pf") {
    h.channels = 1;
  } else {
    fail("{}: not a PFM file: expected 'PF' or 'Pf' on the first line, found '{}'", name, magic);
  }
  const std::string_view w = next_token(bytes, pos);
  const std::string_view hh = next_token(bytes, pos);
  auto parse_int = [&](std::string_view token, const char* what) {
    long long v = 0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
    if (token.empty() || r.ec != std::errc() || r.ptr != token.data() + token.size())
      fail("{}: corrupt PFM header: expected the {} as an integer, found '{}'", name, what, token);
    return v;
  };
  h.width = parse_int(w, "width");
  h.height = parse_int(hh, "height");
  check_dimensions(name, h.width, h.height);
  const std::string_view scale_token = next_token(bytes, pos);
  double scale = 0;
  const auto r =
      std::from_chars(scale_token.data(), scale_token.data() + scale_token.size(), scale);
  if (scale_token.empty() || r.ec != std::errc() ||
      r.ptr != scale_token.data() + scale_token.size() || scale == 0 || !std::isfinite(scale))
    fail(
        "{}: corrupt PFM header: expected a non-zero scale (negative for little-endian), found "
        "'{}'",
        name, scale_token);
  h.little_endian = scale < 0;
  if (pos >= bytes.size())
    fail("{}: truncated PFM file: the header ends before the pixel data", name);
  h.data_offset = pos + 1;  // exactly one whitespace byte after the scale
  return h;
}

}  // namespace

ImageInfo pfm_info(const std::string& name, Bytes bytes) {
  const PfmHeader h = parse_header(name, bytes);
  return {static_cast<int>(h.width), static_cast<int>(h.height), h.channels, "pfm"};
}

Image decode_pfm(const std::string& name, Bytes bytes) {
  const PfmHeader h = parse_header(name, bytes);
  // Checked before the image is allocated: a header of a few bytes can claim 2^28 pixels.
  const std::size_t need = static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.height) *
                           static_cast<std::size_t>(h.channels) * 4;
  const std::size_t have = bytes.size() - std::min(bytes.size(), h.data_offset);
  if (have < need)
    fail("{}: truncated PFM file: {} x {} x {} floats need {} bytes of pixel data, found {}", name,
         h.width, h.height, h.channels, need, have);
  Image image(static_cast<int>(h.width), static_cast<int>(h.height), h.channels);
  const std::size_t row = static_cast<std::size_t>(h.width) * h.channels;
  const bool swap = h.little_endian != (std::endian::native == std::endian::little);
  for (std::size_t y = 0; y < static_cast<std::size_t>(h.height); ++y) {
    // File row y counts from the bottom.
    const std::uint8_t* src = bytes.data() + h.data_offset + y * row * 4;
    float* dst = image.data.data() + (static_cast<std::size_t>(h.height) - 1 - y) * row;
    for (std::size_t i = 0; i < row; ++i) {
      std::uint32_t u;
      std::memcpy(&u, src + 4 * i, 4);
      if (swap) u = __builtin_bswap32(u);
      dst[i] = std::bit_cast<float>(u);
    }
  }
  return image;
}

std::string encode_pfm(const std::string& name, const Image& image) {
  if (image.channels != 1 && image.channels != 3)
    fail("{}: PFM holds 1 or 3 channels, the image has {}", name, image.channels);
  std::string out = fmt::format("{}\n{} {}\n-1.0\n", image.channels == 3 ? "PF" : "Pf", image.width,
                                image.height);
  const std::size_t header = out.size();
  const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
  out.resize(header + image.data.size() * 4);
  for (std::size_t y = 0; y < static_cast<std::size_t>(image.height); ++y) {
    const float* src = image.data.data() + (static_cast<std::size_t>(image.height) - 1 - y) * row;
    std::memcpy(out.data() + header + y * row * 4, src, row * 4);  // little-endian host
  }
  return out;
}

}  // namespace relight::io::detail
