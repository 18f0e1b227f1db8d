#include "io/dng.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "io/codecs.h"

namespace relight::io {

namespace {

enum TiffType : std::uint16_t { kByte = 1, kAscii = 2, kShort = 3, kLong = 4, kRational = 5,
                                kSRational = 10 };

/// One IFD entry: its type, count and value bytes (little-endian).
struct Entry {
  std::uint16_t type = kLong;
  std::uint32_t count = 0;
  std::string bytes;
};

void put16(std::string& s, std::uint32_t v) {
  s += static_cast<char>(v & 0xff);
  s += static_cast<char>((v >> 8) & 0xff);
}
void put32(std::string& s, std::uint32_t v) {
  put16(s, v & 0xffff);
  put16(s, v >> 16);
}

Entry shorts(std::vector<std::uint32_t> v) {
  Entry e{kShort, static_cast<std::uint32_t>(v.size()), {}};
  for (auto x : v) put16(e.bytes, x);
  return e;
}
Entry longs(std::vector<std::uint32_t> v) {
  Entry e{kLong, static_cast<std::uint32_t>(v.size()), {}};
  for (auto x : v) put32(e.bytes, x);
  return e;
}
Entry bytes(std::vector<std::uint32_t> v) {
  Entry e{kByte, static_cast<std::uint32_t>(v.size()), {}};
  for (auto x : v) e.bytes += static_cast<char>(x);
  return e;
}
Entry ascii(const std::string& s) {
  Entry e{kAscii, static_cast<std::uint32_t>(s.size() + 1), s};
  e.bytes += '\0';
  return e;
}
/// Rationals with a fixed denominator (signed when `sign`).
Entry rationals(const std::vector<double>& v, bool sign, double denominator = 1e6) {
  Entry e{sign ? kSRational : kRational, static_cast<std::uint32_t>(v.size()), {}};
  for (double x : v) {
    double den = denominator;
    while (std::abs(x) * den > 2e9) den /= 10;
    const auto num = static_cast<std::int64_t>(std::llround(x * den));
    put32(e.bytes, static_cast<std::uint32_t>(static_cast<std::int32_t>(num)));
    put32(e.bytes, static_cast<std::uint32_t>(den));
  }
  return e;
}

/// XYZ (D65) -> linear sRGB: as DNG's ColorMatrix1 it says "the camera sees linear sRGB".
const std::vector<double> kXyzToSrgb = {3.2404542, -1.5371385, -0.4985314, -0.9692660, 1.8760108,
                                        0.0415560, 0.0556434,  -0.2040259, 1.0572252};

/// Bytes of an IFD with its out-of-line values, to be placed at file offset `at`.
std::string ifd_bytes(const std::map<std::uint16_t, Entry>& entries, std::uint32_t at) {
  const std::uint32_t ifd_size = 2 + 12 * static_cast<std::uint32_t>(entries.size()) + 4;
  std::string ifd, data;
  put16(ifd, static_cast<std::uint32_t>(entries.size()));
  for (const auto& [tag, e] : entries) {
    put16(ifd, tag);
    put16(ifd, e.type);
    put32(ifd, e.count);
    if (e.bytes.size() <= 4) {
      std::string v = e.bytes;
      v.resize(4, '\0');
      ifd += v;
    } else {
      put32(ifd, at + ifd_size + static_cast<std::uint32_t>(data.size()));
      data += e.bytes;
      if (data.size() % 2) data += '\0';
    }
  }
  put32(ifd, 0);
  return ifd + data;
}

/// A TIFF of IFD 0 (`main`), its Exif IFD (`exif`, tag 34665) and the pixels (tag 273).
std::string tiff_file(std::map<std::uint16_t, Entry> main,
                      const std::map<std::uint16_t, Entry>& exif, const std::string& pixels) {
  main[34665] = longs({0});
  main[273] = longs({0});
  const auto main_size = static_cast<std::uint32_t>(ifd_bytes(main, 8).size());
  const std::uint32_t exif_at = 8 + main_size;
  const std::string exif_ifd = ifd_bytes(exif, exif_at);
  main[34665] = longs({exif_at});
  main[273] = longs({exif_at + static_cast<std::uint32_t>(exif_ifd.size())});
  std::string out = "II";
  put16(out, 42);
  put32(out, 8);
  return out + ifd_bytes(main, 8) + exif_ifd + pixels;
}

}  // namespace

void write_dng(const std::filesystem::path& path, const Image& linear, const DngOptions& o) {
  const std::string name = path.string();
  if (linear.channels != 3 || linear.width < 2 || linear.height < 2 || linear.width % 2 ||
      linear.height % 2)
    fail("{}: a DNG needs a 3-channel image of even width and height, got {}x{}x{}", name,
         linear.width, linear.height, linear.channels);
  if (!(0 <= o.black && o.black < o.white && o.white <= 65535))
    fail("{}: DNG levels must satisfy 0 <= black < white <= 65535, got {} and {}", name, o.black,
         o.white);
  for (double n : o.as_shot_neutral)
    if (!(n > 0.0 && n <= 1.0)) fail("{}: as-shot neutral values must be in (0, 1], got {}", name, n);
  for (double n : o.daylight_neutral)
    if (!(n > 0.0 && n <= 1.0)) fail("{}: daylight neutral values must be in (0, 1], got {}", name, n);
  detail::check_finite(name, linear, "refusing to write");
  std::string pixels;
  pixels.reserve(linear.pixel_count() * 2);
  const double range = o.white - o.black;
  for (int y = 0; y < linear.height; ++y)
    for (int x = 0; x < linear.width; ++x) {
      const int c = (y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2);  // RGGB
      const double v = linear.at(x, y, c) * o.as_shot_neutral[static_cast<std::size_t>(c)];
      const double code = std::clamp(std::round(o.black + v * range), double(o.black),
                                     double(o.white));
      put16(pixels, static_cast<std::uint32_t>(code));
    }
  const auto w = static_cast<std::uint32_t>(linear.width);
  const auto h = static_cast<std::uint32_t>(linear.height);
  std::map<std::uint16_t, Entry> e;
  e[254] = longs({0});
  e[256] = longs({w});
  e[257] = longs({h});
  e[258] = shorts({16});
  e[259] = shorts({1});
  e[262] = shorts({32803});  // CFA
  e[271] = ascii("relight");
  e[272] = ascii("synthetic DNG");
  e[274] = shorts({1});
  e[277] = shorts({1});
  e[278] = longs({h});
  e[279] = longs({w * h * 2});
  e[284] = shorts({1});
  if (!o.date_time.empty()) e[306] = ascii(o.date_time);
  e[33421] = shorts({2, 2});
  e[33422] = bytes({0, 1, 1, 2});
  std::map<std::uint16_t, Entry> x;  // the Exif IFD
  if (o.shutter > 0) x[33434] = rationals({o.shutter}, false, 1e9);
  if (o.aperture > 0) x[33437] = rationals({o.aperture}, false, 1000);
  if (o.iso > 0) x[34855] = shorts({static_cast<std::uint32_t>(std::lround(o.iso))});
  if (!o.date_time.empty()) x[36867] = ascii(o.date_time);
  e[50706] = bytes({1, 4, 0, 0});
  e[50707] = bytes({1, 1, 0, 0});
  e[50708] = ascii("relight synthetic DNG");
  e[50714] = longs({static_cast<std::uint32_t>(o.black)});
  e[50717] = longs({static_cast<std::uint32_t>(o.white)});
  std::vector<double> matrix = kXyzToSrgb;
  for (std::size_t i = 0; i < matrix.size(); ++i) matrix[i] *= o.daylight_neutral[i / 3];
  e[50721] = rationals(matrix, true, 1e6);
  e[50728] = rationals({o.as_shot_neutral[0], o.as_shot_neutral[1], o.as_shot_neutral[2]}, false);
  e[50778] = shorts({21});  // D65
  write_file_atomic(path, tiff_file(e, x, pixels));
}

}  // namespace relight::io
