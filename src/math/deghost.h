#pragma once
/// Ghost removal for exposure brackets: moving content (people, curtains) is taken from one
/// reference exposure. Every bracket's radiance estimate X_k(z) / t_k is compared per pixel
/// and channel with an anchor: the reference exposure where it is well exposed, else the
/// well-exposed bracket nearest to it in exposure. A bracket is a ghost at a pixel when both
/// are well exposed and differ by more than `threshold_stops`, or when it is clipped (dark)
/// where the anchor predicts a well-exposed code. The ghost bits are dilated by `dilate`
/// pixels, so a moving edge does not leave a rim.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "math/image.h"
#include "math/response.h"

namespace relight::math {

/// Options of detect_ghosts.
struct GhostOptions {
  double threshold_stops = 0.5;  ///< disagreement beyond which a bracket is a ghost
  double low = 0.5 / 255.0, high = 254.5 / 255.0;  ///< clipping levels on stored values
  double well_exposed = 0.2;     ///< hat weight above which a code is compared
  int dilate = 2;                ///< square dilation radius of the ghost bits, pixels
};

/// Per pixel, bit k = bracket k is a ghost there (never the reference's bit).
struct GhostMap {
  std::vector<std::uint32_t> bits;
  std::size_t ghosted_pixels = 0;  ///< pixels with some bit set
  int reference = 0;               ///< the reference bracket's index
};

/// The bracket that serves as reference: the middle one by exposure (the shorter of the two
/// middle ones for an even count, which clips less).
int reference_bracket(std::span<const double> exposures);

/// Ghost bits of `images` (<= 32, one size) under `exposures`, read at (x - dx, y - dy) with
/// `shifts` (empty: none) through `response`.
GhostMap detect_ghosts(std::span<const Image* const> images, std::span<const double> exposures,
                       std::span<const std::array<int, 2>> shifts, const CameraResponse& response,
                       const GhostOptions& options);

}  // namespace relight::math
