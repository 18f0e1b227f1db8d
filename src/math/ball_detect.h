#pragma once
/// Finding a mirror ball (chrome sphere) in a photograph, for probes declared without a circle.
/// Circles follow probe.h's Circle convention: pixel (x, y) covers [x, x+1) x [y, y+1).
///
/// Method: the image's luminance, log-compressed so any value range (8-bit codes, linear HDR)
/// behaves alike, is searched at a working resolution (<= options.work_size px on its long
/// side) by a gradient Hough transform (every edge pixel votes for centres along its gradient,
/// both ways, for every radius in range; each centre peak gets the radius with the most
/// radially-oriented edge pixels per unit of circumference). Each candidate is then refined at
/// full resolution: the strongest radial step is located to sub-pixel precision on rays from
/// the centre, and a robust (Tukey-weighted, Gauss-Newton) geometric circle fit to those rim
/// points rejects rays whose step belongs to an occluder or clutter.
///
/// Confidence in [0, 1] is the product of cues of how a chrome ball looks:
///  - rim: of the rays with a radial step (where the ball reflects what is behind it, it can
///    match the background: no evidence either way), the share whose step lies on the fitted
///    circle, corrected for chance agreement, times (0.5 + 0.5 x the share with a step);
///  - size: arc / (arc + 10), arc the rim length (px) found: a tiny circle fits clutter by chance;
///  - contrast: a mirror ball shrinks the whole environment into a disk, so its interior has
///    more local detail (mean |Laplacian|) than the image at large and the ring around it; a
///    plain or smoothly shaded disk (a matte ball, a plate) has almost none:
///    0.35 + 0.65 q / (q + 1.5), q that ratio;
///  - continuity: the reflected environment is one continuous picture, so the interior (0.25 r
///    to 0.6 r) shows no concentric step of one sign (a washer, a lens, a plate's lip):
///    0.5 + 0.5 (1 - that step's share of the rays);
///  - highlight: the ball reflects the lights, the brightest things in the scene:
///    0.6 + 0.4 (peak inside / the image's 99.9th percentile)^4, in the log tone scale.
/// Measured on the synthetic set of tests/unit/math/ball_detect_test.cpp: chrome balls score
/// 0.26 .. 0.49 (noise, occlusion included), clutter without a ball 0.13 at most; a matte
/// ball or a washer beside the chrome ball can score up to ~0.42 but ranks below it.
#include <vector>

#include "math/image.h"

namespace relight::math {

/// One circle found, in image pixels, and how much it looks like a chrome ball (0 .. 1).
struct BallCircle {
  double cx = 0;
  double cy = 0;
  double r = 0;
  double confidence = 0;
};

/// Candidates best first (highest confidence); may be empty (no circular edge at all).
struct BallSearch {
  std::vector<BallCircle> candidates;
};

/// Search limits. Radii are fractions of min(width, height).
struct BallSearchOptions {
  double min_radius_fraction = 0.03;
  double max_radius_fraction = 0.5;
  int max_candidates = 5;
  int work_size = 400;  ///< long side of the coarse Hough search, pixels
};

/// Confidence at or above which a candidate is a found ball (the probe stages accept it).
inline constexpr double kConvincingBall = 0.2;

/// Finds mirror-ball candidates in `rgb` (1, 3 or 4 channels, any value range; non-finite and
/// negative values count as 0). Images smaller than 5 x 5 give no candidates.
BallSearch find_mirror_ball(const Image& rgb, const BallSearchOptions& options = {});

}  // namespace relight::math
