#include "cli/report_encode.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include "io/image_io.h"

namespace relight::cli {
namespace {

std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[n] = c;
  }
  return t;
}

std::uint32_t crc32(const std::array<std::uint32_t, 256>& t, std::string_view bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = t[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put_u32(std::string& out, std::uint32_t v) {
  out.push_back(static_cast<char>((v >> 24) & 0xFF));
  out.push_back(static_cast<char>((v >> 16) & 0xFF));
  out.push_back(static_cast<char>((v >> 8) & 0xFF));
  out.push_back(static_cast<char>(v & 0xFF));
}

void put_chunk(std::string& out, const std::array<std::uint32_t, 256>& t, std::string_view type,
               std::string_view data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type);
  body.append(data);
  out.append(body);
  put_u32(out, crc32(t, body));
}

}  // namespace

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v =
        (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16) |
        (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8) |
        static_cast<unsigned char>(bytes[i + 2]);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(kAlphabet[(v >> 6) & 63]);
    out.push_back(kAlphabet[v & 63]);
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string png_bytes(const Rgb8& image) {
  assert(image.width > 0 && image.height > 0 &&
         image.rgb.size() == static_cast<std::size_t>(image.width) * image.height * 3);
  const auto table = crc_table();
  // Raw scanlines: a filter byte (0) then the row.
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  std::string raw;
  raw.reserve((row + 1) * static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(image.px(0, y)), row);
  }
  // zlib stream of stored blocks.
  std::string z;
  z.push_back(static_cast<char>(0x78));
  z.push_back(static_cast<char>(0x01));
  std::size_t at = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    const bool last = at + n == raw.size();
    z.push_back(static_cast<char>(last ? 1 : 0));
    z.push_back(static_cast<char>(n & 0xFF));
    z.push_back(static_cast<char>((n >> 8) & 0xFF));
    z.push_back(static_cast<char>(~n & 0xFF));
    z.push_back(static_cast<char>((~n >> 8) & 0xFF));
    z.append(raw, at, n);
    at += n;
  } while (at < raw.size());
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521u;
    b = (b + a) % 65521u;
  }
  put_u32(z, (b << 16) | a);

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(image.width));
  put_u32(ihdr, static_cast<std::uint32_t>(image.height));
  ihdr.append(
      std::string("\x08\x02\x00\x00\x00", 5));  // 8-bit RGB, deflate, filter 0, no interlace
  put_chunk(png, table, "IHDR", ihdr);
  put_chunk(png, table, "IDAT", z);
  put_chunk(png, table, "IEND", {});
  return png;
}

std::string png_data_uri(std::string_view png) { return "data:image/png;base64," + base64(png); }

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out.push_back(c);
    }
  }
  return out;
}

Rgb8 to_display(const Image& image, bool linear, double scale) {
  Rgb8 out;
  out.width = image.width;
  out.height = image.height;
  out.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  const int ch = image.channels;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const float* p = image.pixel(x, y);
      std::uint8_t* q = out.px(x, y);
      for (int c = 0; c < 3; ++c) {
        float v = p[ch >= 3 ? c : 0];
        if (!std::isfinite(v)) v = 0.0f;
        if (linear) v = io::srgb_from_linear(static_cast<float>(v * scale));
        v = std::clamp(v, 0.0f, 1.0f);
        q[c] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
      }
    }
  return out;
}

double auto_exposure(const Image& linear) {
  std::vector<float> lum;
  lum.reserve(linear.pixel_count());
  const int ch = linear.channels;
  for (std::size_t i = 0; i < linear.pixel_count(); ++i) {
    const float* p = linear.data.data() + i * static_cast<std::size_t>(ch);
    const float l = ch >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
    if (std::isfinite(l) && l > 0.0f) lum.push_back(l);
  }
  if (lum.empty()) return 1.0;
  const std::size_t k = std::min(lum.size() - 1, lum.size() * 99 / 100);
  std::nth_element(lum.begin(), lum.begin() + static_cast<std::ptrdiff_t>(k), lum.end());
  const double p99 = lum[k];
  return p99 > 0.0 ? 1.0 / p99 : 1.0;
}

Rgb8 downscale(const Rgb8& image, int max_width, int max_height) {
  if (image.width <= max_width && image.height <= max_height) return image;
  const double f = std::max(static_cast<double>(image.width) / max_width,
                            static_cast<double>(image.height) / max_height);
  Rgb8 out;
  out.width = std::max(1, static_cast<int>(image.width / f));
  out.height = std::max(1, static_cast<int>(image.height / f));
  out.rgb.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  for (int y = 0; y < out.height; ++y) {
    const int y0 = y * image.height / out.height;
    const int y1 = std::max(y0 + 1, (y + 1) * image.height / out.height);
    for (int x = 0; x < out.width; ++x) {
      const int x0 = x * image.width / out.width;
      const int x1 = std::max(x0 + 1, (x + 1) * image.width / out.width);
      std::array<double, 3> sum{};
      for (int yy = y0; yy < y1; ++yy)
        for (int xx = x0; xx < x1; ++xx)
          for (int c = 0; c < 3; ++c) sum[static_cast<std::size_t>(c)] += image.px(xx, yy)[c];
      const double n = static_cast<double>((y1 - y0) * (x1 - x0));
      for (int c = 0; c < 3; ++c)
        out.px(x, y)[c] =
            static_cast<std::uint8_t>(std::lround(sum[static_cast<std::size_t>(c)] / n));
    }
  }
  return out;
}

namespace {
constexpr double kCodeDecades = 8.0;
constexpr double kCodeSteps = 32766.0;
constexpr std::array<std::array<std::uint8_t, 3>, 9> kViridis = {{{68, 1, 84},
                                                                  {72, 40, 120},
                                                                  {62, 73, 137},
                                                                  {49, 104, 142},
                                                                  {38, 130, 142},
                                                                  {31, 158, 137},
                                                                  {53, 183, 121},
                                                                  {110, 206, 88},
                                                                  {253, 231, 37}}};
}  // namespace

std::uint16_t weight_code(double w, double scale) {
  assert(scale > 0);
  if (!std::isfinite(w) || w == 0.0) return 0;
  const double l = std::clamp(std::log10(std::fabs(w) / scale), -kCodeDecades, 0.0);
  const auto m =
      static_cast<std::uint16_t>(1 + std::lround((l + kCodeDecades) / kCodeDecades * kCodeSteps));
  return static_cast<std::uint16_t>(m | (w < 0 ? 0x8000u : 0u));
}

double weight_from_code(std::uint16_t code, double scale) {
  if (code == 0) return 0.0;
  const int m = code & 0x7FFF;
  const double v = scale * std::pow(10.0, (m - 1) / kCodeSteps * kCodeDecades - kCodeDecades);
  return (code & 0x8000u) ? -v : v;
}

std::array<std::uint8_t, 3> viridis(double t) {
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  const double x = t * (kViridis.size() - 1);
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(x), kViridis.size() - 2);
  const double f = x - static_cast<double>(i);
  std::array<std::uint8_t, 3> c{};
  for (int ch = 0; ch < 3; ++ch)
    c[ch] =
        static_cast<std::uint8_t>(std::lround(kViridis[i][ch] * (1 - f) + kViridis[i + 1][ch] * f));
  return c;
}

std::string viridis_css_gradient() {
  std::string s = "linear-gradient(to right";
  for (const auto& c : kViridis)
    s += ",rgb(" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) +
         ")";
  return s + ")";
}

}  // namespace relight::cli
