#include "io/envmap.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "base/error.h"
#include "base/files.h"
#include "io/codecs.h"
#include "io/image_io.h"

namespace relight::io {

namespace {

// The sRGB decoding curve (IEC 61966-2-1), encoded [0, 1] -> linear [0, 1].
float linear_from_srgb(float encoded) {
  const float v = std::clamp(encoded, 0.0f, 1.0f);
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

}  // namespace

bool is_integer_image(const std::filesystem::path& path) {
  const ImageInfo info = read_image_info(path);
  if (info.format == "tiff")
    return !detail::tiff_float_samples(path.string(), read_file_bytes(path));
  return info.format == "png" || info.format == "jpeg" || info.format == "tga";
}

Image read_envmap(const std::filesystem::path& path, EnvMapFixes* fixes) {
  EnvMapFixes f;
  const bool integer = is_integer_image(path);
  Image in = read_image(path);
  f.source_channels = in.channels;
  if (in.channels != 1 && in.channels != 3 && in.channels != 4)
    fail("{}: an env map needs 1 (grey), 3 (RGB) or 4 (RGBA) channels, found {}", path.string(),
         in.channels);
  // RGB files are fixed in place (no second copy of a 4096 x 2048 map); others are converted.
  Image out;
  if (in.channels == 3) {
    out = std::move(in);
  } else {
    out = Image(in.width, in.height, 3);
    out.attributes = in.attributes;
    const std::size_t pixels = in.pixel_count();
    const auto ch = static_cast<std::size_t>(in.channels);
    for (std::size_t q = 0; q < pixels; ++q)
      for (std::size_t c = 0; c < 3; ++c) out.data[q * 3 + c] = in.data[q * ch + (ch == 1 ? 0 : c)];
  }
  if (integer) {
    f.srgb_decoded = true;
    for (float& v : out.data) v = linear_from_srgb(v);
  }
  for (float& v : out.data) {
    if (v < 0.0f) {
      ++f.negative;
      f.most_negative = std::min(f.most_negative, v);
      v = 0.0f;
    }
  }
  if (fixes) *fixes = f;
  return out;
}

std::optional<std::string> envmap_header_warning(const std::filesystem::path& path) {
  if (!is_integer_image(path)) return std::nullopt;
  const ImageInfo info = read_image_info(path);
  return fmt::format(
      "{} is an 8/16-bit {} picture, not an HDR map: its values are decoded as sRGB, and its "
      "light sources are clipped at 1, so relit frames come out too dim and flat; use an HDR map "
      "(.exr, .hdr, .pfm) for radiometric results",
      path.string(),
      info.format == "jpeg"   ? "JPEG"
      : info.format == "tga"  ? "TGA"
      : info.format == "tiff" ? "TIFF"
                              : "PNG");
}

std::string envmap_size_hint(const std::filesystem::path& path, int width, int height) {
  if (width != height || width <= 0) return {};
  return fmt::format(
      " (a square image is a light probe, not a lat-long map: unwrap it first with "
      "'relight-pipeline probe {} --from angular --out map.exr' for a Debevec angular map, or "
      "'--from ball' for a mirror-ball photo)",
      path.string());
}

}  // namespace relight::io
