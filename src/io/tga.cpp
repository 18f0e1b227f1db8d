// Truevision TGA: uncompressed (type 2 colour, 3 grey) and RLE (10, 11); 24/32-bit BGR(A)
// colour or 8-bit grey. Descriptor bit 5 set = top-left origin, clear = bottom-left (rows are
// flipped so the Image is top row first); bit 4 = right-to-left columns (flipped too).
#include <algorithm>

#include "base/error.h"
#include "io/codecs.h"

namespace relight::io::detail {
namespace {

constexpr std::size_t kHeaderSize = 18;

struct TgaHeader {
  int type = 0;
  int width = 0;
  int height = 0;
  int bytes_per_pixel = 0;
  int channels = 0;
  bool top_down = false;
  bool right_to_left = false;
  std::size_t data_offset = 0;
};

int u16(Bytes b, std::size_t at) { return b[at] | (b[at + 1] << 8); }

TgaHeader parse_header(const std::string& name, Bytes bytes) {
  if (bytes.size() < kHeaderSize)
    fail("{}: truncated TGA file: {} bytes, the header needs {}", name, bytes.size(), kHeaderSize);
  TgaHeader h;
  const int id_length = bytes[0];
  const int colour_map_type = bytes[1];
  h.type = bytes[2];
  const int map_length = u16(bytes, 5);
  const int map_entry_bits = bytes[7];
  h.width = u16(bytes, 12);
  h.height = u16(bytes, 14);
  const int bits = bytes[16];
  const int descriptor = bytes[17];
  if (h.type == 1 || h.type == 9)
    fail("{}: colour-mapped TGA (type {}) is not supported: expected type 2, 3, 10 or 11", name,
         h.type);
  if (h.type != 2 && h.type != 3 && h.type != 10 && h.type != 11)
    fail("{}: corrupt or unsupported TGA header: image type {}, expected 2, 3, 10 or 11", name,
         h.type);
  if (colour_map_type > 1)
    fail("{}: corrupt TGA header: colour map type {}, expected 0 or 1", name, colour_map_type);
  const bool grey = h.type == 3 || h.type == 11;
  if (grey ? bits != 8 : bits != 24 && bits != 32)
    fail("{}: unsupported TGA pixel size {} bits for type {}: expected {}", name, bits, h.type,
         grey ? "8" : "24 or 32");
  check_dimensions(name, h.width, h.height);
  h.bytes_per_pixel = bits / 8;
  h.channels = grey ? 1 : bits == 32 ? 4 : 3;
  h.top_down = (descriptor & 0x20) != 0;
  h.right_to_left = (descriptor & 0x10) != 0;
  h.data_offset = kHeaderSize + static_cast<std::size_t>(id_length) +
                  (colour_map_type == 1 ? static_cast<std::size_t>(map_length) *
                                              static_cast<std::size_t>((map_entry_bits + 7) / 8)
                                        : 0);
  return h;
}

}  // namespace

ImageInfo tga_info(const std::string& name, Bytes bytes) {
  const TgaHeader h = parse_header(name, bytes);
  return {h.width, h.height, h.channels, "tga"};
}

Image decode_tga(const std::string& name, Bytes bytes) {
  const TgaHeader h = parse_header(name, bytes);
  const std::size_t pixels = static_cast<std::size_t>(h.width) * h.height;
  const std::size_t bpp = static_cast<std::size_t>(h.bytes_per_pixel);
  if (h.data_offset > bytes.size())
    fail("{}: truncated TGA file: the header and ID fields end past the end of the file", name);
  std::size_t pos = h.data_offset;
  const std::size_t have = bytes.size() - pos;
  // The sizes are checked before anything is allocated: a header of a few bytes can claim
  // 2^28 pixels. An RLE packet covers at most 128 pixels and takes at least 1 + bpp bytes.
  if ((h.type == 2 || h.type == 3) && have < pixels * bpp)
    fail("{}: truncated TGA file: {} x {} pixels need {} bytes of pixel data, found {}", name,
         h.width, h.height, pixels * bpp, have);
  if ((h.type == 10 || h.type == 11) && have < (pixels + 127) / 128 * (1 + bpp))
    fail("{}: truncated TGA RLE data: {} x {} pixels need at least {} bytes, found {}", name,
         h.width, h.height, (pixels + 127) / 128 * (1 + bpp), have);
  std::vector<std::uint8_t> raw(pixels * bpp);
  if (h.type == 2 || h.type == 3) {
    std::copy_n(bytes.data() + pos, raw.size(), raw.data());
  } else {
    // Packets may cross row boundaries (many writers do), so decode one pixel stream.
    std::size_t done = 0;
    while (done < pixels) {
      if (pos >= bytes.size())
        fail("{}: truncated TGA RLE data at pixel {} of {}", name, done, pixels);
      const int packet = bytes[pos++];
      const std::size_t count = static_cast<std::size_t>(packet & 0x7f) + 1;
      if (done + count > pixels)
        fail("{}: corrupt TGA RLE data: a packet at pixel {} overflows the image ({} pixels)", name,
             done, pixels);
      const std::size_t need = (packet & 0x80) ? bpp : count * bpp;
      if (pos + need > bytes.size())
        fail("{}: truncated TGA RLE data at pixel {} of {}", name, done, pixels);
      if (packet & 0x80) {
        for (std::size_t i = 0; i < count; ++i)
          std::copy_n(bytes.data() + pos, bpp, raw.data() + (done + i) * bpp);
      } else {
        std::copy_n(bytes.data() + pos, need, raw.data() + done * bpp);
      }
      pos += need;
      done += count;
    }
  }
  Image image(h.width, h.height, h.channels);
  for (int y = 0; y < h.height; ++y) {
    const int row = h.top_down ? y : h.height - 1 - y;
    for (int x = 0; x < h.width; ++x) {
      const int col = h.right_to_left ? h.width - 1 - x : x;
      const std::uint8_t* p = raw.data() + (static_cast<std::size_t>(y) * h.width + x) * bpp;
      float* dst = image.pixel(col, row);
      if (h.channels == 1) {
        dst[0] = p[0] / 255.0f;
      } else {  // stored B, G, R[, A]
        dst[0] = p[2] / 255.0f;
        dst[1] = p[1] / 255.0f;
        dst[2] = p[0] / 255.0f;
        if (h.channels == 4) dst[3] = p[3] / 255.0f;
      }
    }
  }
  return image;
}

}  // namespace relight::io::detail
