// The tiled matrix-product path of relight_frames (pixel tiles shared out to worker threads,
// half tiles widened per worker) against the straightforward per-frame loop.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "stages/relight.h"
#include "stages/stack.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

namespace {

Stack random_stack(int n, int w, int h, io::DType dtype, std::vector<std::uint32_t> index,
                   unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Stack s = Stack::in_memory(n, w, h, dtype, std::move(index));
  for (int i = 0; i < n; ++i) {
    Image img(w, h, 3);
    for (float& v : img.data) v = u(rng);
    s.set_image(i, img);
  }
  return s;
}

FrameWeights random_frame_weights(int k, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Weights w;
  w.rotations = k;
  w.lights = n;
  w.angles_deg.assign(static_cast<std::size_t>(k), 0.0);
  w.w.resize(static_cast<std::size_t>(k) * n * 3);
  for (double& v : w.w) v = u(rng);
  return frame_weights(w, {});
}

/// Every pixel whose index is not a multiple of 3 or 5 (irregular gaps, ascending).
std::vector<std::uint32_t> sparse_pixels(int w, int h) {
  std::vector<std::uint32_t> index;
  for (std::uint32_t q = 0; q < static_cast<std::uint32_t>(w * h); ++q)
    if (q % 3 != 0 && q % 5 != 0) index.push_back(q);
  return index;
}

/// The number of values of relight_frames(tiling) that differ from the loop's by more than
/// 2e-6 relative (or are not exactly 0 outside a compacted stack's pixels), and checks that
/// the frames come in order, each once.
int mismatches(const StackView& s, const FrameWeights& fw, const RelightTiling& tiling) {
  const std::size_t row = s.row_elements();
  std::vector<float> loop(row);
  int bad = 0, next = 0;
  relight_frames(s, fw, tiling, [&](int first, int count, const float* f) {
    CHECK(first == next);
    next = first + count;
    for (int b = 0; b < count; ++b) {
      relight_frame_loop(s, fw, first + b, loop.data());
      for (std::size_t q = 0; q < row; ++q) {
        const float g = f[static_cast<std::size_t>(b) * row + q], l = loop[q];
        if (!(std::abs(g - l) <= 2e-6f * std::max(1.0f, std::abs(l)))) ++bad;
      }
    }
  });
  CHECK(next == fw.frames);
  return bad;
}

}  // namespace

TEST_CASE("relight tiled: equals the loop for f32/f16, compacted/full, odd tiles, K = 1") {
  const int n = 13, w = 19, h = 11;  // 209 pixels; the sparse mask keeps 111 (prime-ish)
  const auto index = sparse_pixels(w, h);
  REQUIRE(index.size() == 111);
  for (io::DType dtype : {io::DType::f32, io::DType::f16})
    for (bool compacted : {false, true}) {
      CAPTURE(static_cast<int>(dtype));
      CAPTURE(compacted);
      const Stack stack =
          random_stack(n, w, h, dtype, compacted ? index : std::vector<std::uint32_t>{}, 21);
      const StackView v = stack.view();
      REQUIRE(v.compacted() == compacted);
      for (int k : {1, 9}) {
        CAPTURE(k);
        const FrameWeights fw = random_frame_weights(k, n, 22);
        // Tiles of 7 (dividing neither 209 nor 111), one tile for everything, single pixels;
        // blocks of one frame, 4 frames and all; 1 and 3 workers.
        for (std::size_t tile : {std::size_t{7}, std::size_t{1000}, std::size_t{1}})
          for (std::size_t frames : {std::size_t{1}, std::size_t{4}, std::size_t{100}})
            for (int threads : {1, 3}) {
              CAPTURE(tile);
              CAPTURE(frames);
              CAPTURE(threads);
              RelightTiling t;
              t.block_bytes = frames * v.stored_row_elements() * sizeof(float);
              t.tile_pixels = tile;
              t.threads = threads;
              CHECK(mismatches(v, fw, t) == 0);
            }
        // The defaults.
        CHECK(mismatches(v, fw, RelightTiling{}) == 0);
      }
    }
}

TEST_CASE("relight tiled: a wrong weight is caught (the comparison can fail)") {
  const int n = 5, w = 8, h = 6;
  const Stack stack = random_stack(n, w, h, io::DType::f32, {}, 31);
  FrameWeights fw = random_frame_weights(3, n, 32);
  FrameWeights off = fw;
  off.plane[1][2 * n + 4] *= 1.001f;  // frame 2, light 4, green: 0.1% heavier
  const std::size_t row = stack.view().row_elements();
  std::vector<float> loop(row);
  relight_frame_loop(stack.view(), off, 2, loop.data());
  int bad = 0;
  RelightTiling t;
  t.tile_pixels = 5;
  relight_frames(stack.view(), fw, t, [&](int first, int count, const float* f) {
    for (int b = 0; b < count; ++b)
      if (first + b == 2)
        for (std::size_t q = 0; q < row; ++q)
          if (std::abs(f[b * row + q] - loop[q]) > 2e-6f * std::max(1.0f, std::abs(loop[q]))) ++bad;
  });
  CHECK(bad > 0);
}

TEST_CASE("relight tiled: frames per block are bounded by the block and rounded to 4s") {
  const Stack stack = Stack::in_memory(3, 4, 2, io::DType::f16, {1, 2, 5});
  const StackView v = stack.view();
  const std::size_t frame = v.stored_row_elements() * sizeof(float);  // 36 bytes
  CHECK(frames_per_block(v, 100, 0) == 1);
  CHECK(frames_per_block(v, 100, 7 * frame) == 7);
  CHECK(frames_per_block(v, 100, 11 * frame + 3) == 8);
  CHECK(frames_per_block(v, 5, 11 * frame) == 5);
}
