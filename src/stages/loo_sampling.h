#pragma once
/// Leave-one-light-out on a sample (issue 16, item 5): the error of predicting light k's image
/// from the other lights, measured on a random sample of the lights and of the object's pixels,
/// with the sampling error of the estimate stated. Exhaustive when both sample sizes are 0 (or
/// cover the whole capture): then the standard error is 0.
///
/// Estimator. For each sampled light k the relative RMSE over the sampled pixels q is
/// sqrt(R_k), R_k = sum_q a_q / sum_q b_q with a_q = sum_c (pred - ref)^2 and b_q = sum_c ref^2
/// (a ratio estimator; with every pixel it is exactly compare_images' relative RMSE). Its
/// variance from pixel sampling (n of N pixels, without replacement) is, by the delta method,
///   var(R_k) = (1 - n/N) s^2(a - R_k b) / (n mean(b)^2),   var(sqrt R_k) = var(R_k) / (4 R_k).
/// The mean over m of M lights (two-stage sampling) has variance
///   (1 - m/M) s^2_between / m + (m/M) sum_k var(sqrt R_k) / m^2,
/// whose square root is the stated standard error (95% interval: +- 1.96 of it).
#include <cstdint>
#include <functional>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "math/image.h"

namespace relight::stages {

/// How leave-one-light-out predicts the missing image from the other lights.
enum class LooInterpolation {
  nearest,   ///< point integration: the directional env falls in the Voronoi cell of the
             ///< nearest remaining light, whose image is used (scaled by the intensities)
  gaussian,  ///< an angular-Gaussian blend of the remaining lights,
             ///< w_j ~ exp((d_j . d_k - 1) / sigma^2), weights summing to 1
};

/// The weights w_j (w_k = 0, summing to 1) with which the lights j != k predict light k.
std::vector<double> left_out_weights(const artifacts::LightSet& lights, int k,
                                     LooInterpolation interpolation, double sigma_rad);

/// Sample sizes; 0 means all.
struct LooSampling {
  int lights = 64;
  int pixels = 4096;
  std::uint64_t seed = 1;
};

/// One sampled light's result.
struct LooLight {
  int light = 0;
  double relative_rmse = 0;
  double psnr_db = 0;  ///< over the sampled pixels, peak = their reference maximum
  double rmse = 0;
  double variance = 0;  ///< of relative_rmse, from pixel sampling (0 when every pixel is used)
};

/// The estimate for one interpolation.
struct LooEstimate {
  std::vector<LooLight> lights;  ///< the sampled lights, ascending
  int lights_total = 0;
  std::size_t pixels_sampled = 0, pixels_total = 0;
  double mean_relative_rmse = 0;
  double max_relative_rmse = 0;
  double mean_psnr_db = 0;
  double standard_error = 0;  ///< of mean_relative_rmse (see the file comment)
};

/// The lights and pixels a sampling draws: the sampled light indices (ascending) and the
/// stored-pixel indices j of `stack` (ascending) among those where `mask` (stack size, may be
/// null) is > 0.5. Deterministic for a seed. Throws UserError when no pixel is left.
struct LooDraw {
  std::vector<int> lights;
  std::vector<std::uint32_t> stored;  ///< sampled stored pixels
  std::size_t candidates = 0;         ///< stored pixels inside the mask
};
LooDraw draw_sample(const artifacts::StackView& stack, const Image* mask, const LooSampling& s);

/// The drawn pixels of every image copied out of a stack (f32, in the draw's order), with the
/// draw renumbered to them: leave-one-light-out then reads n pixels per image instead of
/// faulting in the whole mapping, and the stack's pages are dropped from the resident set as
/// each image is copied (the evaluate node runs beside the frames node, which maps the same
/// stack: issue 16's peak memory). When the sample is more than a quarter of the stack, the
/// stack itself is used (view() is the stack's view and draw() the draw). Same values, same
/// order: the estimate is identical either way.
class LooSample {
 public:
  LooSample(const artifacts::Stack& stack, const LooDraw& draw);
  const artifacts::StackView& view() const { return view_; }
  const LooDraw& draw() const { return draw_; }
  bool copied() const { return !values_.empty(); }

 private:
  std::vector<float> values_;
  std::vector<std::uint32_t> pixels_;
  artifacts::StackView view_;
  LooDraw draw_;
};

/// Leave-one-light-out of the drawn lights on the drawn pixels (see the file comment).
/// `progress(done, total)` is called after each light (may be empty).
LooEstimate estimate_left_out(const artifacts::StackView& stack,
                              const artifacts::LightSet& lights, const LooDraw& draw,
                              LooInterpolation interpolation, double sigma_rad,
                              const std::function<void(int, int)>& progress = {});

}  // namespace relight::stages
