#include "stages/relight.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/blas.h"
#include "math/near_light.h"
#include "stages/parallel.h"
#include "stages/params.h"
#include "stages/stack.h"
#include "stages/shared_params.h"

namespace relight::stages {

using artifacts::frame_file_name;
using artifacts::image_from_planar;
using artifacts::read_weights;
using artifacts::scatter_planar;
using artifacts::Stack;
using artifacts::StackView;
using artifacts::Weights;
using artifacts::write_frame_set_index;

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
  if (weights.anchors) {
    const artifacts::WeightAnchors& an = *weights.anchors;
    fw.anchors = an;
    fw.anchors.w.clear();
    fw.anchor_plane.resize(static_cast<std::size_t>(an.count()));
    for (int a = 0; a < an.count(); ++a)
      for (int c = 0; c < 3; ++c) {
        auto& pl = fw.anchor_plane[static_cast<std::size_t>(a)][c];
        pl.resize(kn);
        for (int k = 0; k < fw.frames; ++k)
          for (int i = 0; i < fw.lights; ++i) {
            const std::size_t at = static_cast<std::size_t>(k) * fw.lights + i;
            const float v = static_cast<float>(
                an.w[(static_cast<std::size_t>(a) * kn + at) * 3 + c] *
                fw.scale[static_cast<std::size_t>(k)]);
            if (!std::isfinite(v))
              fail("relight: near-light weight of frame {} light {} is not finite; check "
                   "exposure_stops ({})",
                   k, i, options.exposure_stops);
            pl[at] = v;
          }
      }
  }
  return fw;
}

double anchor_weight(const artifacts::WeightAnchors& an, int ax, int ay, double x, double y) {
  auto coord = [](double v, double lo, double hi, int n) {
    const double t = hi != lo ? (v - lo) / (hi - lo) * (n - 1) : 0.0;
    return std::clamp(t, 0.0, static_cast<double>(n - 1));
  };
  const double tx = coord(x, an.x0, an.x1, an.grid_x);
  const double ty = coord(y, an.y1, an.y0, an.grid_y);  // row 0 on top (y1)
  return std::max(0.0, 1.0 - std::abs(tx - ax)) * std::max(0.0, 1.0 - std::abs(ty - ay));
}

namespace {

/// relight_frames for near-light weights: one product per anchor, blended per pixel.
void relight_frames_near(const StackView& stack, const FrameWeights& weights,
                         const RelightTiling& tiling, const FrameSink& sink) {
  const std::size_t p = stack.pixels();
  const std::size_t s = stack.stored_pixels();
  const int per = frames_per_block(
      stack, weights.frames, tiling.block_bytes > 0 ? tiling.block_bytes : default_block_bytes(stack));
  const artifacts::WeightAnchors& an = weights.anchors;
  // Per stored pixel its world (x, y), for the blend.
  std::vector<double> wx(s), wy(s);
  for (std::size_t q = 0; q < s; ++q) {
    const std::size_t pix = stack.compacted() ? stack.pixel_index[q] : q;
    const math::Vec3 x = math::surface_point(
        an.geometry, stack.width, stack.height,
        static_cast<double>(pix % static_cast<std::size_t>(stack.width)),
        static_cast<double>(pix / static_cast<std::size_t>(stack.width)));
    wx[q] = x.x;
    wy[q] = x.y;
  }
  std::vector<float> beta(s);
  for (int first = 0; first < weights.frames; first += per) {
    const int count = std::min(per, weights.frames - first);
    std::vector<float> acc(static_cast<std::size_t>(count) * 3 * p, 0.0f);
    for (int a = 0; a < an.count(); ++a) {
      bool any = false;
      for (std::size_t q = 0; q < s; ++q) {
        beta[q] = static_cast<float>(anchor_weight(an, a % an.grid_x, a / an.grid_x, wx[q], wy[q]));
        any = any || beta[q] > 0.0f;
      }
      if (!any) continue;
      FrameWeights sub;
      sub.frames = count;
      sub.lights = weights.lights;
      for (int c = 0; c < 3; ++c) {
        const auto& pl = weights.anchor_plane[static_cast<std::size_t>(a)][c];
        sub.plane[c].assign(pl.begin() + static_cast<std::ptrdiff_t>(first) * weights.lights,
                            pl.begin() + static_cast<std::ptrdiff_t>(first + count) * weights.lights);
      }
      sub.scale.assign(weights.scale.begin() + first, weights.scale.begin() + first + count);
      RelightTiling t = tiling;
      t.block_bytes = static_cast<std::size_t>(count) * stack.stored_row_elements() * sizeof(float);
      relight_frames(stack, sub, t, [&](int f0, int c, const float* frames) {
        for (int b = 0; b < c; ++b) {
          const float* row = frames + static_cast<std::size_t>(b) * 3 * p;
          float* out = acc.data() + static_cast<std::size_t>(f0 + b) * 3 * p;
          for (int ch = 0; ch < 3; ++ch)
            for (std::size_t q = 0; q < s; ++q) {
              if (beta[q] == 0.0f) continue;
              const std::size_t pix = stack.compacted() ? stack.pixel_index[q] : q;
              out[ch * p + pix] += beta[q] * row[ch * p + pix];
            }
        }
      });
    }
    sink(first, count, acc.data());
  }
}

}  // namespace

std::size_t default_block_bytes(const StackView& stack) {
  // A u8 stack is widened again for every block, so its blocks are sized as for the f32
  // stack of the same values (a quarter of it; about 6 blocks for 360 frames).
  const std::size_t bytes =
      stack.dtype == io::DType::u8 ? stack.bytes() * sizeof(float) : stack.bytes();
  return std::max<std::size_t>(bytes * 25 / 100, stack.stored_row_elements() * sizeof(float));
}

int frames_per_block(const StackView& stack, int frames, std::size_t block_bytes) {
  const std::size_t row_bytes = std::max<std::size_t>(stack.stored_row_elements(), 1) * 4;
  int per = static_cast<int>(std::clamp<std::size_t>(
      block_bytes / row_bytes, 1, static_cast<std::size_t>(std::max(frames, 1))));
  if (per >= 8) per -= per % 4;
  return per;
}


void relight_frames(const StackView& stack, const FrameWeights& weights,
                    const RelightTiling& tiling, const FrameSink& sink) {
  assert(weights.lights == stack.images);
  if (weights.frames <= 0) return;
  if (!weights.anchor_plane.empty()) {
    relight_frames_near(stack, weights, tiling, sink);
    return;
  }
  const int n = stack.images;
  const std::size_t s = stack.stored_pixels();
  const std::size_t row = stack.stored_row_elements();
  // Half and u8 stacks are widened to float tile by tile; f32 stacks are read in place.
  const bool widen = stack.dtype != io::DType::f32;
  const int per_block =
      frames_per_block(stack, weights.frames,
                       tiling.block_bytes > 0 ? tiling.block_bytes : default_block_bytes(stack));
  const std::size_t tile = std::clamp<std::size_t>(
      tiling.tile_pixels > 0 ? tiling.tile_pixels : (stack.dtype == io::DType::f16 ? 96 : 1024), 1,
      std::max<std::size_t>(s, 1));
  const std::size_t tiles = (s + tile - 1) / tile;
  const math::BlasSingleThreadScope single_threaded_blas;
  const int threads =
      std::clamp(tiling.threads > 0 ? tiling.threads : single_threaded_blas.threads(), 1, 256);
  const int tile_threads = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(tiles, 1)));
  // The block of frames: per_block rows of 3S (the stored pixels), written tile by tile.
  std::vector<float> out(static_cast<std::size_t>(per_block) * row);
  // Half and u8 stacks: per worker, one plane's tile of every image widened (N x tile).
  std::vector<float> widened(widen ? static_cast<std::size_t>(tile_threads) * n * tile : 0);
  // Compacted stacks: each frame of the block is scattered into one full frame (0 outside the
  // stored pixels, written once) and handed over alone.
  std::vector<float> full(stack.compacted() ? stack.row_elements() : 0, 0.0f);
  constexpr std::size_t kScatterChunk = 1 << 15;
  const std::size_t scatter_chunks = (s + kScatterChunk - 1) / kScatterChunk;
  const int scatter_threads = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(threads), 3 * scatter_chunks));
  for (int k0 = 0; k0 < weights.frames; k0 += per_block) {
    const int kb = std::min(per_block, weights.frames - k0);
    std::atomic<std::size_t> next_tile{0};
    on_threads(tile_threads, [&](int worker) {
      float* buf = widen ? widened.data() + static_cast<std::size_t>(worker) * n * tile : nullptr;
      for (std::size_t j = next_tile++; j < tiles; j = next_tile++) {
        const std::size_t p0 = j * tile;
        const std::size_t t = std::min(tile, s - p0);
        for (int c = 0; c < 3; ++c) {
          const float* b = nullptr;
          std::ptrdiff_t ldb = 0;
          if (widen) {
            for (int i = 0; i < n; ++i)
              stack.widen(static_cast<std::size_t>(i) * row + c * s + p0, t,
                          buf + static_cast<std::size_t>(i) * t);
            b = buf;
            ldb = static_cast<std::ptrdiff_t>(t);
          } else {
            b = stack.f32 + c * s + p0;
            ldb = static_cast<std::ptrdiff_t>(row);
          }
          math::gemm_f32(kb, static_cast<int>(t), n, 1.0f,
                         weights.plane[c].data() + static_cast<std::size_t>(k0) * n, n, b, ldb,
                         0.0f, out.data() + c * s + p0, static_cast<std::ptrdiff_t>(row));
        }
      }
    });
    if (!stack.compacted()) {
      sink(k0, kb, out.data());
      continue;
    }
    const std::size_t p = stack.pixels();
    const std::uint32_t* idx = stack.pixel_index;
    for (int b = 0; b < kb; ++b) {
      const float* frame = out.data() + static_cast<std::size_t>(b) * row;
      std::atomic<std::size_t> next_chunk{0};
      on_threads(scatter_threads, [&](int) {
        for (std::size_t j = next_chunk++; j < 3 * scatter_chunks; j = next_chunk++) {
          const std::size_t c = j / scatter_chunks;
          const std::size_t q0 = (j % scatter_chunks) * kScatterChunk;
          const std::size_t q1 = std::min(s, q0 + kScatterChunk);
          const float* src = frame + c * s;
          float* dst = full.data() + c * p;
          for (std::size_t q = q0; q < q1; ++q) dst[idx[q]] = src[q];
        }
      });
      sink(k0 + b, 1, full.data());
    }
  }
}

void relight_frames(const StackView& stack, const FrameWeights& weights, std::size_t block_bytes,
                    const FrameSink& sink) {
  RelightTiling tiling;
  tiling.block_bytes = block_bytes;
  relight_frames(stack, weights, tiling, sink);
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
  std::vector<float> conv(stack.dtype != io::DType::f32 ? row : 0);
  for (int i = 0; i < stack.images; ++i) {
    const float* src = nullptr;
    if (stack.dtype == io::DType::f32) {
      src = stack.f32 + static_cast<std::size_t>(i) * row;
    } else {
      stack.widen(static_cast<std::size_t>(i) * row, row, conv.data());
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

void release_free_heap() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

namespace {
constexpr SlotDecl kRelightInputs[] = {
    {"stack", Arity::one, ArtifactType::stack},
    {"pixels", Arity::optional, ArtifactType::pixel_list},
    {"weights", Arity::one, ArtifactType::weights},
    {"angles", Arity::one, ArtifactType::angles},
};
constexpr OutputDecl kRelightOutputs[] = {
    {"relit", "relit/", ArtifactType::frames},
};
constexpr ParamDecl kRelightParams[] = {
    kNormaliseParam,
    kExposureStopsParam,
    {.name = "precision",
     .type = ParamType::choice,
     .default_json = R"("float")",
     .choices = "float|half",
     .user = true,
     .doc = "Arithmetic of the stack product (the stack's precision decides: see stack.precision).",
     .planner = true},
    {.name = "object_frames",
     .type = ParamType::boolean,
     .default_json = R"(false)",
     .user = true,
     .doc = "Also keep the object-only relit frames (float EXR) as node relight/<env>; always "
            "made for captures with ground truth (evaluate/truth reads them).",
     .planner = true},
};
}  // namespace

RELIGHT_STAGE_KIND(relight) = {"relight",      2,          kRelightInputs, kRelightOutputs,
                               kRelightParams, run_relight};

void run_relight(const StageIO& io) {
  ParamReader pr(relight_stage_kind_relight, io.params);
  RelightOptions o;
  o.normalise =
      pr.choice("normalise") == "none" ? Normalisation::none : Normalisation::max_channel_sum;
  o.exposure_stops = pr.number("exposure_stops");
  pr.finish();
  release_free_heap();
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
  write_frame_set_index(dir, w.angles_deg, fw.scale);
}

}  // namespace relight::stages
