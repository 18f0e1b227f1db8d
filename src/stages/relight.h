#pragma once
/// Relighting (thesis 4.2.4, eq. 4.9-4.16): every frame is X_k = sum_i w_ki X_i per colour
/// channel. All K frames come from ONE matrix product per colour plane,
/// (K x N weights) x (N x P plane of the stack), on the BLAS (stack.h says why the stack is
/// planar), computed tile by tile of pixels (relight_frames). Frames are produced in blocks of
/// frames so the output buffer stays a bounded fraction of the stack; a half-precision or u8
/// stack is converted to float tile by tile, so memory stays near the smaller stack.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "artifacts/stack.h"
#include "artifacts/weights.h"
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
  /// Near lights (artifacts/weights.h): per anchor the three K x N planes, scaled by `scale`
  /// like `plane`; a pixel is relit with the bilinear blend of its four anchors (relight_frames).
  /// Empty for distant lights.
  std::vector<std::array<std::vector<float>, 3>> anchor_plane;
  artifacts::WeightAnchors anchors;  ///< the grid (its w unused here)
};

/// The bilinear weight of anchor (ax, ay) of `anchors` at world (x, y) (clamped to the grid):
/// in [0, 1], and the weights of all anchors sum to 1 at any point.
double anchor_weight(const artifacts::WeightAnchors& anchors, int ax, int ay, double x, double y);

/// Applies normalisation and exposure to `weights`. A frame whose weight sums are all 0 (a
/// black env map) is left at 0 rather than divided by 0. Throws UserError when a resulting
/// weight is not finite (e.g. an exposure of +1000 stops).
FrameWeights frame_weights(const artifacts::Weights& weights, const RelightOptions& options);

/// Receives frames [first, first + count) as `count` planar rows of 3P floats each (full
/// frames: a compacted stack's frames are 0 outside its pixels).
using FrameSink = std::function<void(int first, int count, const float* frames)>;

/// How relight_frames splits its work. Zeros pick the defaults.
struct RelightTiling {
  /// Bytes of the block of frames computed per pass over the stack (at least one frame of the
  /// stored pixels); 0: default_block_bytes.
  std::size_t block_bytes = 0;
  /// Stored pixels per tile; 0: 96 for a half stack (every image's tile of one plane, widened
  /// to float, stays in L2), 1024 for a float stack (multiplied in place) and for a u8 stack
  /// (widened: the float stack's tiling, so its frames are the float stack's bit for bit).
  std::size_t tile_pixels = 0;
  /// Worker threads; 0: the BLAS's thread count (OpenBLAS: the CPUs, or OPENBLAS_NUM_THREADS).
  int threads = 0;
};

/// Relights every frame of `weights` from `stack` and hands them to `sink` in order, from the
/// calling thread. Frames come in blocks (RelightTiling::block_bytes); for each block the
/// stack streams through memory once, in tiles of stored pixels shared out to worker
/// threads: per tile and colour plane one matrix product on the BLAS, (frames of the block x
/// N weights) x (N x tile) of the stack, read in place (f32) or widened to float into a small
/// per-worker buffer first (f16), written straight into the block's frames. The BLAS runs
/// single-threaded meanwhile (math::BlasSingleThreadScope). A compacted stack's block holds
/// the stored pixels; each frame is then scattered into one full frame (0 outside the stored
/// pixels, written once) and handed over alone; a full stack's block is handed over whole.
/// The weights' light count must equal the stack's image count (asserted). Near-light
/// weights (anchor_plane) run the product once per anchor and blend the frames per pixel.
void relight_frames(const artifacts::StackView& stack, const FrameWeights& weights,
                    const RelightTiling& tiling, const FrameSink& sink);

/// relight_frames with blocks of at most `block_bytes` bytes and the other defaults.
void relight_frames(const artifacts::StackView& stack, const FrameWeights& weights,
                    std::size_t block_bytes, const FrameSink& sink);

/// The output block size relight_frames uses by default: 25% of the stack's size in its stored
/// precision (at least one stored frame), which keeps the peak near 1.25 x the stack (fewer
/// blocks pack the stack for the BLAS fewer times: 15% cost the thesis-size run 10 passes). A
/// u8 stack, widened once per block, counts as the f32 stack of its values.
std::size_t default_block_bytes(const artifacts::StackView& stack);

/// The frames per block relight_frames computes for `frames` frames in blocks of
/// `block_bytes`: as many stored frames as fit (at least 1, at most `frames`), rounded down
/// to a multiple of 4 from 8 on (the BLAS kernels' register blocking).
int frames_per_block(const artifacts::StackView& stack, int frames, std::size_t block_bytes);

/// The baseline: frame k by the straightforward loop over images (for each image, add its
/// weighted planes to the frame), single-threaded. `out` receives 3P floats (planar; for a
/// compacted stack the loop runs over the stored pixels and scatters, 0 elsewhere).
void relight_frame_loop(const artifacts::StackView& stack, const FrameWeights& weights, int k,
                        float* out);

/// Returns the heap's free memory to the system (glibc malloc_trim; nothing elsewhere). The
/// relight stage calls it before mapping the stack, so memory freed by earlier work in the
/// process (e.g. the integration's per-rotation cell maps) does not add to its peak.
void release_free_heap();

/// Stage `relight`. Inputs: "stack" (stack.rla), "pixels" (pixels.rla, for a compacted stack
/// only), "weights" (weights.rla), "angles" (weights.json). Params: normalise (max_channel_sum
/// | none), exposure_stops. Output: "relit/" holding NNNN.exr (float, linear) per frame and
/// frames.json ({"angles_deg": [...], "scale": [...]}, scale = FrameWeights::scale).
void run_relight(const StageIO& io);

}  // namespace relight::stages
