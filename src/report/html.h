#pragma once
/// HTML building blocks of the run report: escaped text, numbers as the page writes them,
/// placeholders for what is missing, <img> tags and image files embedded as PNG data URIs.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "report/encode.h"

namespace relight::report {

inline constexpr int kMaxImageWidth = 1024;  ///< embedded images are scaled down to fit this box
inline constexpr int kMaxImageHeight = 1024;
inline constexpr int kMapDisplayWidth = 384;  ///< small env maps are enlarged to about this
inline constexpr std::uintmax_t kMaxRawPngBytes = 3u << 20;  ///< PNGs up to this are embedded as is
inline constexpr std::uintmax_t kMaxVideoBytes = 8u << 20;   ///< larger videos are linked

/// html_escape(s).
inline std::string esc(std::string_view s) { return html_escape(s); }

/// A number as the page shows it: 4 significant digits, scientific below 1e-3 and from 1e6,
/// "–" for NaN and infinities.
std::string num(double v);

/// A dashed box saying that `what` is missing and `why` (data-missing="what").
std::string placeholder(std::string_view what, std::string_view why);

/// <img> of data URI `uri` named `name` (data-name and alt), with `extra` attributes.
std::string img_tag(const std::string& uri, std::string_view name, std::string_view extra = {});

/// An image file as a PNG data URI (the file's own bytes when it is a small PNG), or the reason
/// it cannot be shown.
struct Embedded {
  std::string uri;    ///< empty when the file cannot be shown
  std::string error;  ///< why, when uri is empty
  int width = 0, height = 0;
};

/// Reads image file `path` fully (corrupt data is an error, not a picture) and embeds it no
/// larger than max_w x max_h: linear formats (EXR, HDR, PFM) tone-mapped (auto_exposure), the
/// rest as they are. Never throws.
Embedded embed_image_file(const std::filesystem::path& path, int max_w = kMaxImageWidth,
                          int max_h = kMaxImageHeight);

/// embed_image_file() as an <img> (small pictures enlarged, pixelated), or a placeholder.
std::string image_or_placeholder(const std::filesystem::path& path, std::string_view name,
                                 int max_w = kMaxImageWidth, int max_h = kMaxImageHeight);

/// `s` with every character but letters, digits and '_' as '-' (for element ids).
std::string slug(std::string_view s);

}  // namespace relight::report
