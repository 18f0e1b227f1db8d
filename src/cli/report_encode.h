#pragma once
/// Small encoders for the self-contained run report (report.h): base64, an uncompressed PNG
/// writer (zlib "stored" blocks, so no compression library is needed), HTML escaping and the
/// image conversions the page needs (display encoding, box down-scaling).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "math/image.h"

namespace relight::cli {

/// Standard base64 (RFC 4648, with '=' padding) of `bytes`.
std::string base64(std::string_view bytes);

/// An 8-bit display image: width x height pixels of RGB, row-major, top row first.
struct Rgb8 {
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

/// A display image of `image`: values that are already display-encoded (8/16-bit files) are
/// taken as they are, linear float values (EXR, HDR) are multiplied by `scale` and sRGB-encoded.
/// 1 channel is shown as grey, 4 drop alpha. Values are clamped to [0, 1]; NaN becomes 0.
Rgb8 to_display(const Image& image, bool linear, double scale);

/// A scale for `to_display` of a linear HDR image: the 99th percentile of luminance maps to 1
/// (1 when the image is black).
double auto_exposure(const Image& linear);

/// Box-filtered copy of `image` no wider than `max_width` and no taller than `max_height`
/// (aspect kept); `image` itself when it already fits.
Rgb8 downscale(const Rgb8& image, int max_width, int max_height);

}  // namespace relight::cli
