#pragma once
/// Free-form light stage (thesis 6.1): the direction of a condition's hand-held light, read
/// from the mirror ball's highlight in that condition's picture.
///
/// Why not the brightest pixel, nor the energy centroid of the whole ball: a shiny ball shows
/// the light as a wide saturated blob (its glossy lobe, clipped by an exposure set for the
/// object) plus secondary reflections (the table top, the object), so the brightest pixel is
/// wherever the clipped blob happens to start and the ball's centroid is pulled toward
/// everything else that is lit (thesis 6.1.2, where this made the author click 142 lights by
/// hand). The detector here:
///  1. takes the luminance of the linearised pixels whose centres lie inside the ball's circle;
///     1b. adds the rim's partial pixels (covering >= min_cover of a pixel), unmixed from what
///     is behind the ball: the ball crowds the lights from behind into the last half pixel
///     of its rim, so leaving them out cut those lights' lobes and pulled them 8-20 degrees
///     toward the camera (see Highlight::rim for the measured errors);
///  2. thresholds it at max(quantile q of those values, peak_fraction x the peak), so a
///     saturated plateau is kept whole and dim light elsewhere is dropped;
///  3. splits the pixels above the threshold into 8-connected components and keeps the one
///     with the most energy (sum of luminance): the light's own reflection, not the smaller
///     secondary ones;
///  4. averages the DIRECTIONS that component's pixels show (each pixel sampled s x s times,
///     weighted by luminance): the mirror ball maps image area to solid angle uniformly
///     (dOmega = 4 dA on the unit disk), so this is the energy centroid on the sphere, which
///     for a lobe symmetric about the light is the light's direction exactly, where the
///     image-space centroid is biased by the ball's distortion toward the rim. Sub-pixel by
///     construction.
/// Conventions (DESIGN.md, math/probe.h): orthographic view along -z, ball point (a, b) has
/// normal (a, b, sqrt(1 - a^2 - b^2)) and shows r = 2 (n.v) n - v; directions point from the
/// object toward the light.
#include <string>

#include "math/ball_view.h"
#include "math/image.h"
#include "math/probe.h"
#include "math/vec.h"
#include "stages/stage.h"

namespace relight::stages {

/// Tuning of the detector (defaults are the stage's defaults).
struct HighlightOptions {
  double quantile = 0.99;      ///< q of step 2, in (0, 1)
  double peak_fraction = 0.5;  ///< of step 2, in (0, 1]
  /// The peak must be at least this many times the ball's median luminance (and > 0), else
  /// the ball shows no highlight.
  double min_contrast = 4.0;
  int subsamples = 4;  ///< s of step 4 (per axis)
  /// Step 1b: the rim's partial pixels, unmixed from what is behind the ball (off: only
  /// pixels whose centres lie inside the disk, the old detector).
  bool rim_pixels = true;
  double min_cover = 0.2;  ///< of step 1b: partial pixels covering less are left out
};

/// What the detector found on one ball.
struct Highlight {
  bool found = false;
  std::string reason;  ///< why nothing was found (when !found)
  math::Vec3 direction{0, 0, 1};
  /// Continuous image coordinates (x right, y down; pixel (i, j) covers [i, i+1) x [j, j+1))
  /// of the ball point showing `direction`.
  double x = 0, y = 0;
  /// In [0, 1]: contrast x dominance x rim (below); 0 when !found.
  double confidence = 0;
  double contrast = 0;   ///< 1 - min_contrast x median / peak, clamped to [0, 1]
  double dominance = 0;  ///< the component's share of the energy of all components
  /// 1 / (1 + (pixel_deg / 30)^2): near the rim a pixel of the ball spans tens of degrees of
  /// light direction (the highlight of a light from behind lies in the last ring of pixels),
  /// so the estimate is as coarse. Measured on glare-y balls of radius 12 px (the synth ball
  /// of 96x72 pictures): mean error 1 deg where the highlight is < 60 deg from the view
  /// axis (mean confidence 0.6-0.7), 2.5 deg at 60-80 deg (0.3), 17 deg at 80-90 deg (0.09).
  double rim = 0;
  /// Angle (degrees) the light direction moves per pixel of the ball, radially, at the
  /// highlight: 2 / (r cos alpha) radians, alpha the ball normal's angle from the view axis.
  double pixel_deg = 0;
  double spread_deg = 0;  ///< luminance-weighted RMS angle of the component's directions
  double threshold = 0;   ///< the luminance threshold of step 2
  double peak = 0, median = 0;
  int pixels = 0;         ///< of the chosen component
  int rim_pixels = 0;     ///< partial pixels unmixed (step 1b)
  double background = 0;  ///< luminance behind the ball (step 1b)
  int components = 0;     ///< above the threshold
};

/// Runs the detector on `image` (linear; 1, 3 or 4 channels; alpha ignored) with the ball at
/// `circle` (pixels, must lie inside the image: checked by the caller). Never throws for a
/// ball without a highlight: returns found = false with the reason. Non-finite pixels inside
/// the ball count as 0.
Highlight find_highlight(const Image& image, const math::Circle& circle,
                         const HighlightOptions& options = {});

/// The same through a camera model (math/ball_view.h): a perspective view maps each pixel to
/// the direction a pinhole camera's ray reflects off the ball; an orthographic view is the
/// overload above, bit for bit.
Highlight find_highlight(const Image& image, const math::BallView& view,
                         const HighlightOptions& options = {});

/// Direction shown by the ball at pixel position (px, py) of the image, where integer values
/// are pixel CENTRES (what an image viewer shows when a user clicks pixel (px, py)); positions
/// outside the disk are projected onto the rim.
math::Vec3 direction_from_ball_pixel(const math::Circle& circle, double px, double py);

/// Stage `highlight_direction`: the light direction of one condition. Params:
///  - condition: the condition id (for messages and the output table);
///  - mode: detect (default) | direction | ball_pixel (a manual override from the capture);
///  - detect: circle [cx, cy, r] (pixels), response (linear | gamma | srgb, default gamma;
///    applied to 8/16-bit inputs only, float images are taken as linear), gamma (2.2),
///    quantile, peak_fraction, min_contrast, subsamples, rim_pixels, min_cover
///    (HighlightOptions), min_confidence
///    (default 0.01), on_uncertain (fail | skip, default fail), fov_deg (the manifest's camera
///    field of view; none: the lens in the picture's EXIF, else orthographic);
///  - direction: direction [x, y, z] (any length > 0, object toward the light);
///  - ball_pixel: circle, ball_pixel [x, y] (integer = pixel centre).
/// Inputs (detect only): "ball", the picture showing the ball; optional "exif", the camera's
/// own picture when "ball" is a merge of it (EXIF read there). Output: light.json with
/// condition, source (detected | manual direction | manual ball pixel), direction, theta_deg,
/// phi_deg, ball_pixel (integer = pixel centre), confidence and, when detected, camera
/// ({fov_deg, fov_source: manifest | EXIF 35mm-equivalent | EXIF focal + sensor | orthographic
/// default, guessed}) and the detector's diagnostics.
/// A highlight is uncertain when none is found (the peak under min_contrast x the ball's
/// median: no clear highlight, or a ball clipped over half its area or more) or its confidence is below min_confidence (several bright
/// regions: dominance; the highlight at the rim, where a pixel spans tens of degrees: rim;
/// a peak close to the median: contrast). on_uncertain fail: throws UserError naming the
/// condition and the image, suggesting a manual override; skip: a warning on stderr and
/// light.json with skipped: true and skip_reason (confidence 0 when nothing was found).
void run_highlight_direction(const StageIO& io);

}  // namespace relight::stages
