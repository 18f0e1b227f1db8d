#pragma once
/// Relighting (thesis 4.2.4, eq. 4.9-4.16): every frame is X_k = sum_i w_ki X_i per colour
/// channel. All K frames come from ONE matrix product per colour plane,
/// (K x N weights) x (N x P plane of the stack), on the BLAS (stack.h says why the stack is
/// planar). Frames are produced in blocks of frames so the output buffer stays a bounded
/// fraction of the stack; a half-precision stack is converted to float in tiles of pixels
/// inside each block, so memory stays near the half-size stack.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "stages/integrate.h"
#include "stages/stack.h"
#include "stages/stage.h"

namespace relight::stages {

/// Normalisation of each frame's weights (thesis 4.2.4).
enum class Normalisation {
  max_channel_sum,  ///< eq. 4.10-4.13: divide by the largest per-channel sum of the weights
  none,             ///< radiometric: weights as integrated
};

/// Options of relighting. Defaults: thesis normalisation, no exposure change.
struct RelightOptions {
  Normalisation normalise = Normalisation::max_channel_sum;
  double exposure_stops = 0.0;  ///< frames are multiplied by 2^exposure_stops
};

/// Final per-frame weights as three row-major K x N float matrices, one per channel
/// (plane[c][k * N + i]), with normalisation and exposure applied.
struct FrameWeights {
  int frames = 0;
  int lights = 0;
  std::array<std::vector<float>, 3> plane;
  /// Per frame, the factor the integrated weights were multiplied by: 2^exposure_stops /
  /// alpha_k (alpha_k the largest channel sum, eq. 4.10-4.13; 1 for none or a black frame).
  /// Anything shown beside the object (the background) must be scaled by it too.
  std::vector<double> scale;
};

/// Applies normalisation and exposure to `weights`. A frame whose weight sums are all 0 (a
/// black env map) is left at 0 rather than divided by 0. Throws UserError when a resulting
/// weight is not finite (e.g. an exposure of +1000 stops).
FrameWeights frame_weights(const Weights& weights, const RelightOptions& options);

/// Receives frames [first, first + count) as `count` planar rows of 3P floats each (full
/// frames: a compacted stack's frames are 0 outside its pixels).
using FrameSink = std::function<void(int first, int count, const float* frames)>;

/// Relights every frame of `weights` from `stack` as blocked matrix products on the BLAS and
/// hands them to `sink` in order. Output blocks hold at most `block_bytes` bytes (at least one
/// frame of the stored pixels). A compacted stack multiplies its stored pixels only and
/// scatters each frame into a full frame (one extra frame of memory), handed over one at a
/// time. The weights' light count must equal the stack's image count (asserted).
void relight_frames(const StackView& stack, const FrameWeights& weights, std::size_t block_bytes,
                    const FrameSink& sink);

/// The output block size relight_frames uses by default: 15% of the stack's size in its stored
/// precision (at least one stored frame), which keeps the peak near 1.15 x the stack.
std::size_t default_block_bytes(const StackView& stack);

/// The baseline: frame k by the straightforward loop over images (for each image, add its
/// weighted planes to the frame), single-threaded. `out` receives 3P floats (planar; for a
/// compacted stack the loop runs over the stored pixels and scatters, 0 elsewhere).
void relight_frame_loop(const StackView& stack, const FrameWeights& weights, int k, float* out);

/// Widens `count` IEEE half values to float: the same values as io::floats_from_halves for
/// every bit pattern (Inf included; NaN payloads may be quietened, NaN stays NaN), but with
/// the CPU's F16C instructions when it has them (about 25x faster than the per-element
/// library call, which would otherwise dominate relighting a half stack). Falls back to
/// io::floats_from_halves on other CPUs.
void widen_halves(const std::uint16_t* in, float* out, std::size_t count);

/// Stage `relight`. Inputs: "stack" (stack.rla), "pixels" (pixels.rla, for a compacted stack
/// only), "weights" (weights.rla), "angles" (weights.json). Params: normalise (max_channel_sum
/// | none), exposure_stops. Output: "relit/" holding NNNN.exr (float, linear) per frame and
/// frames.json ({"angles_deg": [...], "scale": [...]}, scale = FrameWeights::scale).
void run_relight(const StageIO& io);

}  // namespace relight::stages
