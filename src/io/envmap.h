#pragma once
/// Env map files as the stages see them: one reader that turns whatever a user gives as an env
/// map (render.envmaps) into linear RGB radiance, so every stage that reads a source env map
/// (voronoi, lighting_basis) gets the same pixels, and messy files either become a valid map or
/// fail naming the file.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "math/image.h"

namespace relight::io {

/// What read_envmap() changed to make the file a linear RGB radiance map.
struct EnvMapFixes {
  int source_channels = 3;     ///< channels of the file: 1 (grey), 3 or 4 (alpha dropped)
  bool srgb_decoded = false;   ///< an 8/16-bit integer file, decoded with the sRGB curve
  std::size_t negative = 0;    ///< samples below 0, set to 0
  float most_negative = 0.0f;  ///< the smallest such sample (0 when none)
};

/// Reads an env map file (any format read_image() knows) as linear RGB radiance:
///  * 1 channel (grey EXR/PFM/PNG) -> the same value in R, G and B; 4 channels -> alpha dropped;
///  * 8/16-bit integer files (PNG, JPEG, TGA, integer TIFF) are display pictures (LDR): their
///    values are decoded with the sRGB curve (IEC 61966-2-1), as a browser shows them;
///    float files (EXR, PFM, Radiance, float TIFF) are taken as linear radiance, unchanged;
///  * negative samples (not a radiance; left by some filters) are set to 0;
///  * NaN or Inf is refused, naming the pixel (read_image() does it).
/// Attributes are kept. Throws UserError naming the file for anything read_image() refuses.
Image read_envmap(const std::filesystem::path& path, EnvMapFixes* fixes = nullptr);

/// True when the file holds 8/16-bit integer samples (PNG, JPEG, TGA, integer TIFF), i.e. a
/// display-encoded LDR picture, from its header only.
bool is_integer_image(const std::filesystem::path& path);

/// A warning for a file given as an env map that read_envmap() accepts but that is likely not
/// what the user meant, from the header only (cheap: validate and run call it for every map):
/// an LDR picture (decoded as sRGB; its light sources are clipped at 1). nullopt when there is
/// nothing to say. Throws UserError like read_image_info() for an unreadable file.
std::optional<std::string> envmap_header_warning(const std::filesystem::path& path);

/// A hint for an env map whose size is not W = 2H: a square image is most likely a light probe
/// (a mirror ball or an angular map), which `relight-pipeline probe` unwraps. Empty otherwise.
std::string envmap_size_hint(const std::filesystem::path& path, int width, int height);

}  // namespace relight::io
