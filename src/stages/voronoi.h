#pragma once
/// Spherical Voronoi cells of the light directions on a lat-long map (thesis 4.2.2): every
/// pixel belongs to the light whose direction is nearest on the sphere, i.e. has the largest
/// dot product with the pixel's direction. Working on the sphere (not in the map's pixel plane,
/// as OpenCV's planar Voronoi would) makes the cells right across the phi = +-pi seam and at
/// the poles, where neighbouring pixels are far apart in the plane but close on the sphere.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "artifacts/cells.h"
#include "artifacts/directions.h"
#include "artifacts/weights.h"
#include "math/image.h"
#include "math/vec.h"
#include "stages/stage.h"

namespace relight::stages {

/// Voronoi cells of `directions` (unit vectors, object toward light) on a W x H lat-long map
/// whose pixels are sampled at u = i + 0.5 + `u_offset`, v = j + 0.5 (u_offset in pixels, in
/// [0, 1) for the rotation machinery of integrate, 0 for the plain map). Ties go to the
/// lowest index. Brute force O(W H N): 0.03 s for 512 x 256 and 253 lights.
/// `directions` must not be empty and W, H >= 1 (asserted; validated by callers).
artifacts::CellMap voronoi_cells(const std::vector<math::Vec3>& directions, int width, int height,
                                 double u_offset = 0.0);

/// voronoi_cells of a light set: its skipped lights (LightSet::skipped) own no cell, the others
/// as above (ties to the lowest index). At least one light must not be skipped (asserted; the
/// light-set reader checks it).
artifacts::CellMap voronoi_cells(const artifacts::LightSet& lights, int width, int height,
                                 double u_offset = 0.0);

/// Lights that show the same direction (dot > 1 - 1e-12: a repeated picture, or two highlights
/// at one ball pixel), skipped lights left out: each group has >= 2 indices, ascending, the
/// groups ordered by their first index.
std::vector<std::vector<std::size_t>> same_direction_groups(const artifacts::LightSet& lights);

/// Merges the pictures of each same-direction group: the group's cell (all of it goes to the
/// group's first light, ties to the lowest index) is shared equally, every light of the group
/// getting the mean of the group's weights, so the relit image uses the group's mean picture
/// under one light (what averaging the pictures and keeping one light would give). In every
/// rotation of `weights` ([rotations, lights, 3], lights as in `lights`).
void share_same_direction_weights(artifacts::Weights& weights, const artifacts::LightSet& lights);

/// A display picture of the cells over `envmap` (linear, same size as the cells): cell borders
/// drawn in white and each light's own pixel marked red, like thesis figure 4.7.
Image draw_cells(const artifacts::CellMap& cells, const Image& envmap,
                 const std::vector<math::Vec3>& directions);

/// Stage `voronoi`. Inputs: "lights" (directions.json), "envmap" (any lat-long image). Params:
/// width, height (working resolution; default the map's own size). Outputs: cells.rla (f32
/// array [H, W] of light indices), envmap.exr (the map resampled to the working resolution,
/// energy preserving), cells.png (the cells over the tone-mapped map).
void run_voronoi(const StageIO& io);

}  // namespace relight::stages
