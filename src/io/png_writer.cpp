// The 8-bit RGB PNG encoder of the relit frames (codecs.h: encode_rgb8_png). Written here
// rather than through OpenCV because a thesis-size run encodes 360 frames of 1.1 megapixels and
// the encoder's choices decide its cost: OpenCV's PNG encoder lets libpng try every filter on
// every row (zlib's default strategy), which measured 35 ms per 1312x864 frame at level 1; the
// Up filter (each byte minus the one above it: rendered frames are smooth vertically as much as
// horizontally) with zlib's Z_RLE strategy measured 23 ms and 14% fewer bytes (issue 16).
// Format: PNG 1.2 (ISO/IEC 15948), one IHDR, one IDAT (a zlib stream of the filtered rows),
// IEND; every chunk with its CRC-32 (zlib's crc32, the PNG polynomial).
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "base/error.h"
#include "io/codecs.h"

namespace relight::io::detail {

namespace {

constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr unsigned char kFilterUp = 2;

void put32(std::string& out, std::uint32_t v) {
  const unsigned char b[4] = {static_cast<unsigned char>(v >> 24),
                              static_cast<unsigned char>(v >> 16),
                              static_cast<unsigned char>(v >> 8), static_cast<unsigned char>(v)};
  out.append(reinterpret_cast<const char*>(b), 4);
}

/// Appends chunk `type` (4 letters) holding `data`: length, type, data, CRC of type + data.
void chunk(std::string& out, const char* type, const unsigned char* data, std::size_t size) {
  put32(out, static_cast<std::uint32_t>(size));
  const std::size_t at = out.size();
  out.append(type, 4);
  if (size > 0) out.append(reinterpret_cast<const char*>(data), size);
  const auto* crc_from = reinterpret_cast<const Bytef*>(out.data() + at);
  put32(out, static_cast<std::uint32_t>(crc32(0L, crc_from, static_cast<uInt>(size + 4))));
}

}  // namespace

std::string encode_rgb8_png(const std::string& name, const std::uint8_t* rgb, int width,
                            int height, int compression) {
  if (width <= 0 || height <= 0)
    fail("{}: cannot encode an empty {}x{} image as .png", name, width, height);
  if (compression < 0 || compression > 9)
    fail("{}: PNG compression level must be 0-9, got {}", name, compression);
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  // One IDAT chunk and one zlib call: both count in 32 bits (PNG chunks to 2^31 - 1 bytes).
  if ((stride + 1) * static_cast<std::size_t>(height) > (std::size_t{1} << 30))
    fail("{}: a {}x{} image is too large for one PNG chunk (at most 1 GiB of rows)", name, width,
         height);
  // The filtered rows: a filter-type byte, then each byte minus the byte above (0 above row 0).
  std::vector<unsigned char> rows((stride + 1) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    unsigned char* o = rows.data() + static_cast<std::size_t>(y) * (stride + 1);
    const std::uint8_t* r = rgb + static_cast<std::size_t>(y) * stride;
    o[0] = kFilterUp;
    if (y == 0) {
      std::memcpy(o + 1, r, stride);
    } else {
      const std::uint8_t* up = r - stride;
      for (std::size_t x = 0; x < stride; ++x) o[1 + x] = static_cast<unsigned char>(r[x] - up[x]);
    }
  }
  z_stream z{};
  if (deflateInit2(&z, compression, Z_DEFLATED, 15, 9, Z_RLE) != Z_OK)
    fail("{}: cannot start zlib to encode the PNG", name);
  // deflateBound is a guess for some levels (stored blocks): grow the output until the end.
  std::vector<unsigned char> packed(deflateBound(&z, static_cast<uLong>(rows.size())) + 64);
  z.next_in = rows.data();
  z.avail_in = static_cast<uInt>(rows.size());
  int rc = Z_OK;
  while (true) {
    z.next_out = packed.data() + z.total_out;
    z.avail_out = static_cast<uInt>(packed.size() - z.total_out);
    rc = deflate(&z, Z_FINISH);
    if (rc != Z_OK && rc != Z_BUF_ERROR) break;
    packed.resize(packed.size() * 2);
  }
  const std::size_t packed_size = z.total_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) fail("{}: zlib could not encode the PNG (error {})", name, rc);
  std::string out(reinterpret_cast<const char*>(kSignature), sizeof kSignature);
  out.reserve(sizeof kSignature + 25 + 12 + packed_size + 12);
  std::string ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  // Bit depth 8, colour type 2 (RGB), deflate, adaptive filtering, no interlace.
  ihdr.append({'\x08', '\x02', '\0', '\0', '\0'});
  chunk(out, "IHDR", reinterpret_cast<const unsigned char*>(ihdr.data()), ihdr.size());
  chunk(out, "IDAT", packed.data(), packed_size);
  chunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace relight::io::detail
