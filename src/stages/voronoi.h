#pragma once
/// Spherical Voronoi cells of the light directions on a lat-long map (thesis 4.2.2): every
/// pixel belongs to the light whose direction is nearest on the sphere, i.e. has the largest
/// dot product with the pixel's direction. Working on the sphere (not in the map's pixel plane,
/// as OpenCV's planar Voronoi would) makes the cells right across the phi = +-pi seam and at
/// the poles, where neighbouring pixels are far apart in the plane but close on the sphere.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "math/image.h"
#include "math/vec.h"
#include "stages/stage.h"

namespace relight::stages {

/// The cell (light index) of every pixel of a W x H lat-long map, row-major, top row first.
struct CellMap {
  int width = 0;
  int height = 0;
  std::vector<std::int32_t> cell;  ///< width * height light indices in [0, N)

  /// The cell of pixel (i, j); i in [0, W), j in [0, H).
  std::int32_t at(int i, int j) const { return cell[static_cast<std::size_t>(j) * width + i]; }
};

/// Voronoi cells of `directions` (unit vectors, object toward light) on a W x H lat-long map
/// whose pixels are sampled at u = i + 0.5 + `u_offset`, v = j + 0.5 (u_offset in pixels, in
/// [0, 1) for the rotation machinery of integrate, 0 for the plain map). Ties go to the
/// lowest index. Brute force O(W H N): 0.03 s for 512 x 256 and 253 lights.
/// `directions` must not be empty and W, H >= 1 (asserted; validated by callers).
CellMap voronoi_cells(const std::vector<math::Vec3>& directions, int width, int height,
                      double u_offset = 0.0);

/// A display picture of the cells over `envmap` (linear, same size as the cells): cell borders
/// drawn in white and each light's own pixel marked red, like thesis figure 4.7.
Image draw_cells(const CellMap& cells, const Image& envmap,
                 const std::vector<math::Vec3>& directions);

/// Reads a cells blob written by run_voronoi (f32 array [H, W] of light indices). Throws
/// UserError naming the file when it is not such an array or holds an index outside [0, n).
CellMap read_cell_map(const std::filesystem::path& path, int light_count);

/// Stage `voronoi`. Inputs: "lights" (directions.json), "envmap" (any lat-long image). Params:
/// width, height (working resolution; default the map's own size). Outputs: cells.rla (f32
/// array [H, W] of light indices), envmap.exr (the map resampled to the working resolution,
/// energy preserving), cells.png (the cells over the tone-mapped map).
void run_voronoi(const StageIO& io);

}  // namespace relight::stages
