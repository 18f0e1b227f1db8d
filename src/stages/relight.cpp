#include "stages/relight.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/blas.h"
#include "stages/frames.h"
#include "stages/params.h"

namespace relight::stages {
namespace {

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2,f16c"))) void widen_halves_f16c(const std::uint16_t* in, float* out,
                                                            std::size_t count) {
  std::size_t q = 0;
  for (; q + 8 <= count; q += 8) {
    __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + q));
    _mm256_storeu_ps(out + q, _mm256_cvtph_ps(h));
  }
  if (q < count) io::floats_from_halves(in + q, out + q, count - q);
}
#endif

}  // namespace

void widen_halves(const std::uint16_t* in, float* out, std::size_t count) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("f16c") && __builtin_cpu_supports("avx2"))
    return widen_halves_f16c(in, out, count);
#endif
  io::floats_from_halves(in, out, count);
}

FrameWeights frame_weights(const Weights& weights, const RelightOptions& options) {
  FrameWeights fw;
  fw.frames = weights.rotations;
  fw.lights = weights.lights;
  const std::size_t kn = static_cast<std::size_t>(fw.frames) * fw.lights;
  for (auto& p : fw.plane) p.assign(kn, 0.0f);
  fw.scale.assign(static_cast<std::size_t>(fw.frames), 1.0);
  const double exposure = std::exp2(options.exposure_stops);
  for (int k = 0; k < fw.frames; ++k) {
    double scale = exposure;
    if (options.normalise == Normalisation::max_channel_sum) {
      double sum[3] = {0, 0, 0};
      for (int i = 0; i < fw.lights; ++i)
        for (int c = 0; c < 3; ++c) sum[c] += weights.at(k, i, c);
      const double alpha = std::max({sum[0], sum[1], sum[2]});
      if (alpha > 0) scale /= alpha;
    }
    fw.scale[static_cast<std::size_t>(k)] = scale;
    for (int i = 0; i < fw.lights; ++i)
      for (int c = 0; c < 3; ++c) {
        const float v = static_cast<float>(weights.at(k, i, c) * scale);
        if (!std::isfinite(v))
          fail(
              "relight: weight of frame {} light {} is not finite ({} x {}); check "
              "exposure_stops ({})",
              k, i, weights.at(k, i, c), scale, options.exposure_stops);
        fw.plane[c][static_cast<std::size_t>(k) * fw.lights + i] = v;
      }
  }
  return fw;
}

std::size_t default_block_bytes(const StackView& stack) {
  return std::max<std::size_t>(stack.bytes() * 15 / 100,
                               stack.stored_row_elements() * sizeof(float));
}

void relight_frames(const StackView& stack, const FrameWeights& weights, std::size_t block_bytes,
                    const FrameSink& sink) {
  assert(weights.lights == stack.images);
  const int n = stack.images;
  const std::size_t s = stack.stored_pixels();
  const std::size_t row = stack.stored_row_elements();
  const int per_block = static_cast<int>(
      std::clamp<std::size_t>(block_bytes / (row * sizeof(float)), 1,
                              static_cast<std::size_t>(std::max(weights.frames, 1))));
  std::vector<float> out(static_cast<std::size_t>(per_block) * row);
  // Compacted stacks: each frame of the block is scattered into one full frame (0 outside the
  // stored pixels, written once) and handed over alone.
  std::vector<float> full(stack.compacted() ? stack.row_elements() : 0, 0.0f);
  // Half stacks: a tile of every image's planes is converted to float, then multiplied.
  const std::size_t tile = std::min<std::size_t>(s, 4096);
  std::vector<float> tile_buf(stack.dtype == io::DType::f16 ? static_cast<std::size_t>(n) * 3 * tile
                                                            : 0);
  for (int k0 = 0; k0 < weights.frames; k0 += per_block) {
    const int kb = std::min(per_block, weights.frames - k0);
    if (stack.dtype == io::DType::f32) {
      for (int c = 0; c < 3; ++c)
        math::gemm_f32(kb, static_cast<int>(s), n, 1.0f,
                       weights.plane[c].data() + static_cast<std::size_t>(k0) * n, n,
                       stack.f32 + c * s, static_cast<std::ptrdiff_t>(row), 0.0f,
                       out.data() + c * s, static_cast<std::ptrdiff_t>(row));
    } else {
      for (std::size_t p0 = 0; p0 < s; p0 += tile) {
        const std::size_t t = std::min(tile, s - p0);
        for (int i = 0; i < n; ++i)
          for (int c = 0; c < 3; ++c)
            widen_halves(stack.f16 + static_cast<std::size_t>(i) * row + c * s + p0,
                         tile_buf.data() + (static_cast<std::size_t>(i) * 3 + c) * t, t);
        for (int c = 0; c < 3; ++c)
          math::gemm_f32(kb, static_cast<int>(t), n, 1.0f,
                         weights.plane[c].data() + static_cast<std::size_t>(k0) * n, n,
                         tile_buf.data() + c * t, static_cast<std::ptrdiff_t>(3 * t), 0.0f,
                         out.data() + c * s + p0, static_cast<std::ptrdiff_t>(row));
      }
    }
    if (!stack.compacted()) {
      sink(k0, kb, out.data());
      continue;
    }
    for (int b = 0; b < kb; ++b) {
      scatter_planar(stack, out.data() + static_cast<std::size_t>(b) * row, full.data());
      sink(k0 + b, 1, full.data());
    }
  }
}

void relight_frame_loop(const StackView& stack, const FrameWeights& weights, int k, float* out) {
  const std::size_t s = stack.stored_pixels();
  const std::size_t row = stack.stored_row_elements();
  std::vector<float> compact(stack.compacted() ? row : 0, 0.0f);
  float* acc = stack.compacted() ? compact.data() : out;
  if (stack.compacted())
    std::fill(out, out + stack.row_elements(), 0.0f);
  else
    std::fill(out, out + row, 0.0f);
  std::vector<float> conv(stack.dtype == io::DType::f16 ? row : 0);
  for (int i = 0; i < stack.images; ++i) {
    const float* src = nullptr;
    if (stack.dtype == io::DType::f32) {
      src = stack.f32 + static_cast<std::size_t>(i) * row;
    } else {
      widen_halves(stack.f16 + static_cast<std::size_t>(i) * row, conv.data(), row);
      src = conv.data();
    }
    for (int c = 0; c < 3; ++c) {
      const float w = weights.plane[c][static_cast<std::size_t>(k) * weights.lights + i];
      const float* x = src + c * s;
      float* o = acc + c * s;
      for (std::size_t q = 0; q < s; ++q) o[q] += w * x[q];
    }
  }
  if (stack.compacted()) scatter_planar(stack, compact.data(), out);
}

void run_relight(const StageIO& io) {
  ParamReader pr("relight", io.params);
  RelightOptions o;
  o.normalise = pr.choice("normalise", "max_channel_sum", {"max_channel_sum", "none"}) == "none"
                    ? Normalisation::none
                    : Normalisation::max_channel_sum;
  o.exposure_stops = pr.number_in("exposure_stops", 0.0, -64.0, 64.0);
  pr.finish();
  const Stack stack = map_stack_input(io);
  const StackView v = stack.view();
  const Weights w = read_weights(io.input("weights"), io.input("angles"));
  if (w.lights != v.images)
    fail("{}: weights are for {} lights but the stack {} holds {} images",
         io.input("weights").string(), w.lights, io.input("stack").string(), v.images);
  const FrameWeights fw = frame_weights(w, o);
  const auto dir = io.output("relit");
  std::filesystem::create_directories(dir);
  relight_frames(v, fw, default_block_bytes(v), [&](int first, int count, const float* frames) {
    for (int b = 0; b < count; ++b) {
      Image img = image_from_planar(frames + static_cast<std::size_t>(b) * v.row_elements(),
                                    v.width, v.height);
      io::write_image(dir / frame_file_name(first + b, ".exr"), img);
      io.report(static_cast<double>(first + b + 1) / fw.frames,
                fmt::format("frame {}/{}", first + b + 1, fw.frames));
    }
  });
  nlohmann::json index;
  index["angles_deg"] = w.angles_deg;
  index["scale"] = fw.scale;
  write_file_atomic(dir / "frames.json", index.dump(1));
}

}  // namespace relight::stages
