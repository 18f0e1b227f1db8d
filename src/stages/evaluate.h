#pragma once
/// Accuracy of relit frames (DESIGN "evaluate"): relative RMSE and PSNR per frame against
/// ground truth, and, for captures without ground truth, leave-one-light-out: the image under
/// light k is predicted from the other lights (relighting with a directional env map toward
/// light k) and compared with the real photograph k.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "math/image.h"
#include "stages/loo_sampling.h"
#include "stages/stage.h"

namespace relight::stages {

/// Error of an image against its reference, over the pixels where `mask` (1 channel, same
/// size) is > 0.5, or all pixels when `mask` is null.
struct ImageError {
  double relative_rmse = 0;  ///< sqrt(sum (a - r)^2 / sum r^2) over all channels
  double psnr_db = 0;        ///< 10 log10(peak^2 / MSE), peak = the reference's maximum;
                             ///< capped at 200 dB for identical images (never Inf)
  double rmse = 0;           ///< sqrt(MSE), linear radiance
};

/// Compares `image` with `reference` (same size and channels; asserted). A black reference
/// gives relative_rmse = rmse (never a division by zero).
ImageError compare_images(const Image& image, const Image& reference, const Image* mask);

/// The leave-one-light-out prediction of image k of `stack` (linear RGB, intensities divided
/// out and the missing light's multiplied back in). `sigma_rad` is used by gaussian. Needs at
/// least 2 lights (asserted).
Image predict_left_out(const artifacts::StackView& stack, const artifacts::LightSet& lights, int k,
                       LooInterpolation interpolation, double sigma_rad);

/// Stage `evaluate`. Params: mode (truth | leave_one_light_out). truth: inputs "frames" (a
/// frame set) and "truth" (one image per frame, in order, or one frame-set folder such as
/// another relight node's relit/), optional "mask"; leave_one_light_out: inputs "stack",
/// "lights", optional "mask", params interpolation (list of nearest, gaussian; default both),
/// sigma_deg (default 10), sample_lights (default 64) and sample_pixels (default 4096; 0 = all,
/// both 0 = exhaustive: the `final` preset) drawn with a fixed seed (loo_sampling.h says how,
/// and how the standard error of each mean is found). Both: image_scale (default 1; the frames' / stack's image scale, the
/// mask is reduced to it as the stack's was). Frames at a reduced image scale against a
/// capture-resolution reference are upsampled bilinearly to it ("summary"; the comparison at
/// the frames' resolution, reference reduced by the area filter, in
/// "summary_at_frame_resolution"). Output: metrics.json with per-frame (or per-light)
/// relative RMSE and PSNR and their means; leave-one-light-out also states its sample
/// ("sampling") and each mean's standard error.
void run_evaluate(const StageIO& io);

}  // namespace relight::stages
