#pragma once
/// The masks artifact: the office-room lighting basis as binary masks on the lat-long map
/// (thesis 5.6), one per condition, written by `lighting_basis`, read by `optimise` and the
/// report.
///
/// On disk: masks.rla, an f32 array blob [N, H, W] (io/image_io.h): element (k, j, i) is 1
/// when lat-long pixel (i, j) belongs to condition k's mask and 0 when not; i in [0, W) along
/// phi, j in [0, H) from the +y pole down, top row first (DESIGN "Conventions"), N the
/// conditions in condition order (the order of the weights artifact's lights).
#include <cstdint>
#include <filesystem>
#include <vector>

namespace relight::artifacts {

/// N binary masks on a W x H lat-long map: member[(k * H + j) * W + i] is 1 when pixel (i, j)
/// belongs to mask k.
struct MaskBasis {
  int width = 0, height = 0, count = 0;
  std::vector<std::uint8_t> member;

  /// Whether pixel (i, j) is in mask k.
  bool in(int k, int i, int j) const {
    return member[(static_cast<std::size_t>(k) * height + j) * width + i] != 0;
  }
  /// Number of pixels of mask k.
  std::size_t pixels(int k) const;
};

/// Writes `basis` as masks.rla at `path` (f32 array [N, H, W] of 0 and 1; atomic). The basis
/// must hold count * height * width >= 1 members (asserted). Throws UserError naming the file
/// on an I/O failure.
void write_masks(const std::filesystem::path& path, const MaskBasis& basis);

/// Reads what write_masks wrote. Throws UserError naming the file when it is missing, damaged
/// or short, is not a 3-d f32 array, or holds a value other than 0 and 1.
MaskBasis read_masks(const std::filesystem::path& path);

}  // namespace relight::artifacts
