#pragma once
/// Small encoders for the self-contained run report (page.h): base64, an uncompressed PNG
/// writer (zlib "stored" blocks, so no compression library is needed), HTML escaping and the
/// 16-bit weight codes the page's script decodes. Display images and colours: display.h.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace relight::report {

/// Standard base64 (RFC 4648, with '=' padding) of `bytes`.
std::string base64(std::string_view bytes);

/// An 8-bit display image: width x height pixels of RGB, row-major, top row first.
struct Rgb8 {
  Rgb8() = default;
  /// A black image of width x height pixels.
  Rgb8(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}

  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes

  std::uint8_t* px(int x, int y) {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
  const std::uint8_t* px(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
};

/// A valid PNG file (8-bit RGB, filter 0, stored deflate blocks) of `image`. The image must not
/// be empty (asserted).
std::string png_bytes(const Rgb8& image);

/// "data:image/png;base64,..." of `png`.
std::string png_data_uri(std::string_view png);

/// Text made safe for HTML element content and double-quoted attributes (& < > " ').
std::string html_escape(std::string_view text);

/// A weight as a 16-bit code for the page's weights viewer (figures_weights.cpp writes the codes,
/// page_assets.cpp's script reads them): 0 for 0, else the sign in bit 15 and
/// 1 + round((log10(|w| / scale) + 8) / 8 * 32766) in bits 0-14, so magnitudes from
/// scale * 1e-8 to scale keep a relative error below 3e-4 (smaller ones are written as
/// scale * 1e-8, larger ones as scale). `scale` must be > 0.
std::uint16_t weight_code(double w, double scale);

/// The weight a weight_code() stands for (what the page's script computes).
double weight_from_code(std::uint16_t code, double scale);

}  // namespace relight::report
