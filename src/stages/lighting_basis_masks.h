#pragma once
/// The office-room lighting basis made of masks (thesis 5.6): each condition owns a binary mask
/// on the lat-long map (its light sources), the dark room owns the residual mask (truth table
/// 5.5: the dark room's mask minus every other mask, so no solid angle is counted twice), and
/// the weight of condition k is the integral of the env map over its mask (eq. 5.9):
///   w_k,c = sum over pixels p of mask k of L_c(p) Omega(p).
/// Two mask sets (low- and high-frequency env maps, thesis 5.7.3) can be given; `auto` picks
/// one from a measured property of the env map: the fraction of its energy that lies in its
/// brightest 1% of solid angle (a point-like sun gives ~1, a uniform sky 0.01).
/// Voronoi cells grouped by condition (find_lights with several lights per condition) are
/// turned into the same kind of masks, so eq. 5.7 is eq. 5.9 on those masks.
#include <cstdint>
#include <string>
#include <vector>

#include "artifacts/masks.h"
#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// Binary membership of a mask image resampled (nearest pixel) to W x H: a pixel is a member
/// when its first channel is > 0.5 (`white_is_light`) or <= 0.5 (the thesis's black masks).
std::vector<std::uint8_t> mask_membership(const Image& mask, int width, int height,
                                          bool white_is_light);

/// The residual mask of truth table 5.5: member where `dark` is a member and no mask of
/// `others` is. `dark` may be empty, meaning the whole sphere. All masks have `size` entries.
std::vector<std::uint8_t> residual_mask(const std::vector<std::vector<std::uint8_t>>& others,
                                        const std::vector<std::uint8_t>& dark, std::size_t size);

/// Overlap removal (5.4.3) of condition k (full window, its light the part condition j lacks)
/// against condition j (half window): every pixel in both masks goes to the condition whose
/// processed probe is brighter there (mean of RGB), so the masks end disjoint and each keeps the
/// light its probe holds. Without probes (empty images) mask k simply loses mask j, which empties
/// k's light out of its mask when the masks are drawn wider than the lights (low-frequency sets).
void remove_overlap(std::vector<std::uint8_t>& mask_k, std::vector<std::uint8_t>& mask_j,
                    const Image& probe_k, const Image& probe_j);

/// Two conditions whose masks shared pixels before make_disjoint.
struct MaskOverlap {
  int a = 0, b = 0;        ///< condition indices, a < b
  std::size_t pixels = 0;  ///< pixels in both masks
};

/// Makes every mask but `skip` (the dark room that gets the residual, or -1) disjoint: a pixel
/// in several masks goes to the condition whose processed probe (`probes`, one per mask, the
/// masks' size, mean of RGB) is brightest there, or without probes (empty) to the lowest
/// index. Returns each pair that shared pixels and how many, in index order.
std::vector<MaskOverlap> make_disjoint(std::vector<std::vector<std::uint8_t>>& masks,
                                       const std::vector<Image>& probes, int skip);

/// Assembles a basis from per-condition memberships (each W x H). When `dark_index` is in
/// range, that condition's mask is replaced by the residual of the others. Throws UserError
/// when a membership has the wrong size.
artifacts::MaskBasis make_mask_basis(std::vector<std::vector<std::uint8_t>> masks, int width,
                                     int height, int dark_index);

/// Masks from Voronoi cells: condition `owner[l]` owns the cell of light l. `cells` holds
/// W x H light indices. Throws UserError when a cell index has no owner.
artifacts::MaskBasis masks_from_cells(const std::vector<std::int32_t>& cells, int width, int height,
                                      const std::vector<int>& owner, int conditions);

/// Eq. 5.9 for every mask: count x 3 weights (radiance x sr), row-major. `envmap` is RGB (a
/// grey map is repeated) of the basis's size (throws UserError otherwise).
/// `factor` (W x H, optional) weights every pixel: the Gaussian kernel of eq. 5.8 on cells.
std::vector<double> integrate_masks(const Image& envmap, const artifacts::MaskBasis& basis,
                                    const std::vector<float>& factor = {});

/// The fixed resolution (width; height half) the auto mask-set measure is taken at, whatever
/// the map's or the working resolution: a decision that flips with resolution is fragile.
inline constexpr int kMaskSetMeasureWidth = 64;

/// Fraction of the map's energy (mean channel x solid angle) held by its brightest pixels
/// that together cover `solid_fraction` of the sphere (the last pixel counted in part),
/// measured on the map area-resampled (energy preserving) to measure_width x measure_width/2
/// (0: at the map's own resolution). 0 for an all-black map.
double bright_energy_fraction(const Image& envmap, double solid_fraction = 0.01,
                              int measure_width = kMaskSetMeasureWidth);

/// Which mask set `auto` chose and why.
struct MaskSetChoice {
  std::string chosen;      ///< "low_freq" or "high_freq"
  double measure = 0.0;    ///< bright_energy_fraction of the env map
  double threshold = 0.0;  ///< high_freq when measure >= threshold
  std::string reason;      ///< one sentence for run.json
};

/// high_freq when bright_energy_fraction(envmap) >= threshold, else low_freq.
MaskSetChoice choose_mask_set(const Image& envmap, double threshold);

/// Stage `lighting_basis`. Inputs: "envmap" (working-resolution lat-long map), and either
/// "masks" (one mask image per condition, in condition order), or "masks_low" and "masks_high"
/// (two such lists), or "cells" (cells.rla of the voronoi stage) with "lights" (lights.json of
/// find_lights). Params: conditions (N, required), mask_set (given | low_freq | high_freq |
/// auto; default given, or auto with two lists), threshold (auto: 0.5, between the clusters of real
/// and procedural maps), white_is_light (true), dark_index (condition index of the dark room or
/// -1), residual (true: the dark room gets the residual mask), rotations_deg ([0]), width/height
/// (working resolution the env map is resampled to, energy preserving; default its own), mask_of
/// (condition index of each mask in the list; default 0..N-1; a dark room without a mask gets the
/// whole sphere), overlaps
/// ([[k, j], ...]: condition k's images had condition j's subtracted, so mask k loses mask j's
/// pixels), units (envmap:
/// eq. 5.9 as the thesis wrote it, radiance x sr; probe: eq. 5.9 divided per channel by the
/// same mask's integral of the condition's own probe, input "probes" (one processed lat-long
/// probe per condition), which puts relit frames in the capture's radiance units; a condition
/// without probe light in its mask gets weight 0 and is named in basis.json), integration
/// (cells: point, eq. 5.7, or gaussian_angular / gaussian_pixel with sigma (deg) / variance
/// (px^2), eq. 5.8, around each cell's light, input "directions"; energy-keeping, integrate.h),
/// condition_ids (for the messages). Masks of any conditions that share pixels are made
/// disjoint (make_disjoint) and each pair is a warning in basis.json. Outputs:
/// weights.rla, weights.json (K x N x 3, as the integrate stage writes them), envmap.exr (the
/// working-resolution map), masks.rla (f32 [N, H, W] of 0/1), basis.json (pixels per mask,
/// the mask set used, the measure and the reason). Throws UserError when a mask set is
/// missing or its count differs from `conditions`.
void run_lighting_basis(const StageIO& io);

}  // namespace relight::stages
