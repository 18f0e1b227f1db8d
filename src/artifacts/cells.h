#pragma once
/// The cells artifact: the spherical Voronoi cell (the index of the nearest light) of every
/// pixel of a lat-long map, written by `voronoi`, read by `integrate`, `lighting_basis` and the
/// report.
///
/// On disk: cells.rla, an f32 array blob [H, W] (io/image_io.h) of light indices, row-major,
/// top row first: element (j, i) is the cell of lat-long pixel (i, j), i in [0, W) along phi,
/// j in [0, H) from the +y pole down (DESIGN "Conventions", math/latlong.h). Each value is a
/// whole number in [0, N), N the light count of the directions artifact it was made from.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace relight::artifacts {

/// The cell (light index) of every pixel of a W x H lat-long map, row-major, top row first.
struct CellMap {
  int width = 0;
  int height = 0;
  std::vector<std::int32_t> cell;  ///< width * height light indices in [0, N)

  /// The cell of pixel (i, j); i in [0, W), j in [0, H).
  std::int32_t at(int i, int j) const { return cell[static_cast<std::size_t>(j) * width + i]; }
};

/// Writes `cells` as cells.rla at `path` (f32 array [H, W] of light indices; atomic). The map
/// must hold width * height >= 1 cells (asserted). Throws UserError naming the file on an I/O
/// failure.
void write_cell_map(const std::filesystem::path& path, const CellMap& cells);

/// Reads a cells blob written by write_cell_map. Throws UserError naming the file when it is
/// missing, damaged or short, is not a 2-d f32 array, or holds a value that is not a whole
/// light index in [0, light_count).
CellMap read_cell_map(const std::filesystem::path& path, int light_count);

}  // namespace relight::artifacts
