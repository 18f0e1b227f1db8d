#include "stages/relight.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/blas.h"
#include "stages/params.h"

namespace relight::stages {

FrameWeights frame_weights(const Weights& weights, const RelightOptions& options) {
  FrameWeights fw;
  fw.frames = weights.rotations;
  fw.lights = weights.lights;
  const std::size_t kn = static_cast<std::size_t>(fw.frames) * fw.lights;
  for (auto& p : fw.plane) p.assign(kn, 0.0f);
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
  return std::max<std::size_t>(stack.bytes() * 15 / 100, stack.row_elements() * sizeof(float));
}

void relight_frames(const StackView& stack, const FrameWeights& weights, std::size_t block_bytes,
                    const FrameSink& sink) {
  assert(weights.lights == stack.images);
  const int n = stack.images;
  const std::size_t p = stack.pixels();
  const std::size_t row = stack.row_elements();
  const int per_block = static_cast<int>(
      std::clamp<std::size_t>(block_bytes / (row * sizeof(float)), 1,
                              static_cast<std::size_t>(std::max(weights.frames, 1))));
  std::vector<float> out(static_cast<std::size_t>(per_block) * row);
  // Half stacks: a tile of every image's planes is converted to float, then multiplied.
  const std::size_t tile = std::min<std::size_t>(p, 16384);
  std::vector<float> tile_buf(stack.dtype == io::DType::f16 ? static_cast<std::size_t>(n) * 3 * tile
                                                            : 0);
  for (int k0 = 0; k0 < weights.frames; k0 += per_block) {
    const int kb = std::min(per_block, weights.frames - k0);
    if (stack.dtype == io::DType::f32) {
      for (int c = 0; c < 3; ++c)
        math::gemm_f32(kb, static_cast<int>(p), n, 1.0f,
                       weights.plane[c].data() + static_cast<std::size_t>(k0) * n, n,
                       stack.f32 + c * p, static_cast<std::ptrdiff_t>(row), 0.0f,
                       out.data() + c * p, static_cast<std::ptrdiff_t>(row));
    } else {
      for (std::size_t p0 = 0; p0 < p; p0 += tile) {
        const std::size_t t = std::min(tile, p - p0);
        for (int i = 0; i < n; ++i)
          for (int c = 0; c < 3; ++c)
            io::floats_from_halves(stack.f16 + static_cast<std::size_t>(i) * row + c * p + p0,
                                   tile_buf.data() + (static_cast<std::size_t>(i) * 3 + c) * t, t);
        for (int c = 0; c < 3; ++c)
          math::gemm_f32(kb, static_cast<int>(t), n, 1.0f,
                         weights.plane[c].data() + static_cast<std::size_t>(k0) * n, n,
                         tile_buf.data() + c * t, static_cast<std::ptrdiff_t>(3 * t), 0.0f,
                         out.data() + c * p + p0, static_cast<std::ptrdiff_t>(row));
      }
    }
    sink(k0, kb, out.data());
  }
}

void relight_frame_loop(const StackView& stack, const FrameWeights& weights, int k, float* out) {
  const std::size_t p = stack.pixels();
  const std::size_t row = stack.row_elements();
  std::fill(out, out + row, 0.0f);
  std::vector<float> conv(stack.dtype == io::DType::f16 ? row : 0);
  for (int i = 0; i < stack.images; ++i) {
    const float* src = nullptr;
    if (stack.dtype == io::DType::f32) {
      src = stack.f32 + static_cast<std::size_t>(i) * row;
    } else {
      io::floats_from_halves(stack.f16 + static_cast<std::size_t>(i) * row, conv.data(), row);
      src = conv.data();
    }
    for (int c = 0; c < 3; ++c) {
      const float w = weights.plane[c][static_cast<std::size_t>(k) * weights.lights + i];
      const float* s = src + c * p;
      float* o = out + c * p;
      for (std::size_t q = 0; q < p; ++q) o[q] += w * s[q];
    }
  }
}

void run_relight(const StageIO& io) {
  ParamReader pr("relight", io.params);
  RelightOptions o;
  o.normalise = pr.choice("normalise", "max_channel_sum", {"max_channel_sum", "none"}) == "none"
                    ? Normalisation::none
                    : Normalisation::max_channel_sum;
  o.exposure_stops = pr.number_in("exposure_stops", 0.0, -64.0, 64.0);
  pr.finish();
  const Stack stack = Stack::map_file(io.input("stack"));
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
      io::write_image(dir / fmt::format("{:04d}.exr", first + b), img);
      io.report(static_cast<double>(first + b + 1) / fw.frames,
                fmt::format("frame {}/{}", first + b + 1, fw.frames));
    }
  });
  nlohmann::json j;
  j["angles_deg"] = w.angles_deg;
  write_file_atomic(dir / "frames.json", j.dump(1));
}

}  // namespace relight::stages
