#pragma once
/// The figures of one result section of the run report: the working-resolution env map with
/// the Voronoi cells or light masks drawn over it and the light directions as dots (thesis figs.
/// 4.7, 5.12), and the weights of every rotation: a heat strip (basis image x rotation), the
/// selected rotation's bar chart (thesis fig. 4.9), the cells or masks filled with their
/// weight, and the data the page's script needs to show any rotation.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "math/image.h"
#include "report/run_results.h"

namespace relight::report {

/// The lighting basis behind one result as the report found it upstream of its relight node,
/// with the reason for each part that is missing (empty when present or not expected).
struct Basis {
  /// Where each part comes from: the nearest upstream node writing it (weights: the relight
  /// node's own); nullopt when no node does.
  std::optional<Artifact> env_out, cells_out, masks_out, dirs_out, weights_out;
  std::optional<Image> env;  ///< the working-resolution env map (linear)
  std::optional<Array> cells, masks, weights;
  std::string env_why, cells_why, masks_why, dir_why, weights_why;
  std::vector<std::array<double, 3>> dirs;  ///< light directions (only those of this basis)
  std::vector<int> dir_group;               ///< condition of each direction, when known
  std::vector<std::string> labels;          ///< names of the basis images
  bool cells_ok = false;                    ///< cells [H, W] of the env map's size
  bool masks_ok = false;                    ///< masks [n, H, W] of the env map's size
  int n_masks = 0;
  int W = 0, H = 0;  ///< the env map's size
  /// The figures' pixel grid: small maps enlarged by `scale` (so borders are thin lines),
  /// large ones sampled every `step` pixels; OW x OH pixels.
  int scale = 1, step = 1, OW = 0, OH = 0;

  int src_x(int ox) const;                  ///< env map column of figure column ox
  int src_y(int oy) const;                  ///< env map row of figure row oy
  int cell_at(int x, int y) const;          ///< cell of pixel (x, y); cells_ok only
  int mask_of(int x, int y) const;          ///< first mask holding the pixel, -1 when none
  bool in_mask(int k, int x, int y) const;  ///< whether mask k holds the pixel; masks_ok only
};

/// Finds and reads the basis of the result whose relight node is `relight_id` among `anc`
/// (its ancestors, nearest first). Never throws.
Basis read_basis(const RunResults& run, const std::vector<std::size_t>& anc,
                 const std::string& relight_id);

/// Figure 1: the env map with cells / masks and directions (or a placeholder), placeholders
/// for what is missing, and the voronoi stage's own cells.png. `sec` prefixes element ids.
std::string basis_figure(const RunResults& run, const Basis& basis, const std::string& sec);

/// Figure 2: the weights of every rotation (heat strip, rotation picker, bar chart, weight map
/// and the viewer's data), or a placeholder when there are no [rotations, lights, 3] weights.
std::string weights_figures(const RunResults& run, const Basis& basis, const std::string& sec);

}  // namespace relight::report
