#include "report/html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <system_error>

#include "base/files.h"
#include "io/image_io.h"
#include "report/display.h"

namespace relight::report {

namespace fs = std::filesystem;

std::string num(double v) {
  if (!std::isfinite(v)) return "–";
  const double a = std::fabs(v);
  if (a != 0.0 && (a < 1e-3 || a >= 1e6)) return fmt::format("{:.3e}", v);
  return fmt::format("{:.4g}", v);
}

std::string placeholder(std::string_view what, std::string_view why) {
  return fmt::format("<div class=\"missing\" data-missing=\"{}\"><b>{}</b>: {}</div>\n", esc(what),
                     esc(what), esc(why));
}

std::string img_tag(const std::string& uri, std::string_view name, std::string_view extra) {
  return fmt::format("<img data-name=\"{}\" alt=\"{}\" src=\"{}\"{}>", esc(name), esc(name), uri,
                     extra);
}

Embedded embed_image_file(const fs::path& path, int max_w, int max_h) {
  Embedded e;
  try {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      e.error = "file not found: " + path.filename().string();
      return e;
    }
    const io::ImageInfo info = io::read_image_info(path);
    const Image image = io::read_image(path);  // the full check: corrupt data throws
    e.width = image.width;
    e.height = image.height;
    if (info.format == "png" && image.width <= max_w && image.height <= max_h &&
        fs::file_size(path, ec) <= kMaxRawPngBytes) {
      const auto bytes = read_file_bytes(path);
      e.uri =
          png_data_uri(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      return e;
    }
    const bool linear = info.format == "exr" || info.format == "hdr" || info.format == "pfm";
    const Rgb8 shown =
        downscale(to_display(image, linear, linear ? auto_exposure(image) : 1.0), max_w, max_h);
    e.width = shown.width;
    e.height = shown.height;
    e.uri = png_data_uri(png_bytes(shown));
  } catch (const std::exception& ex) {
    e.uri.clear();
    e.error = ex.what();
  }
  return e;
}

std::string image_or_placeholder(const fs::path& path, std::string_view name, int max_w,
                                 int max_h) {
  const Embedded e = embed_image_file(path, max_w, max_h);
  if (e.uri.empty()) return placeholder(name, e.error);
  // Small pictures (working-resolution maps, thumbnails) are enlarged on the page, pixelated.
  const int k = e.width > 0 ? std::clamp(kMapDisplayWidth / e.width, 1, 8) : 1;
  if (k == 1) return img_tag(e.uri, name);
  return img_tag(e.uri, name, fmt::format(" width=\"{}\" class=\"map\"", e.width * k));
}

std::string slug(std::string_view s) {
  std::string out;
  for (char c : s) out.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '-');
  return out;
}

}  // namespace relight::report
