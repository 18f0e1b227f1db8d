// `relight-pipeline bench relight`: relights a light-stage-sized stack for every rotation of an
// env map in one run (a) as tiled BLAS matrix products (stages::relight_frames, the pipeline's
// path) and (b) by the straightforward per-frame loop over images (stages::relight_frame_loop),
// on the compacted stack (the object mask's pixels only, what the pipeline stores for a
// capture with an object_mask) in half and single precision, and on full images, and prints
// the times, the ratios (against the loop over full images, the baseline, and like
// for like), frames per second, peak memory against the stack in its stored precision and
// what half precision costs in accuracy.
//
// Memory: each precision's pipeline path runs on its own stack, the smaller (f16) first, so
// the process's peak (getrusage ru_maxrss, which never decreases) read after each is that
// path's peak; /proc/self/status VmHWM, reset before each path (clear_refs), is printed too.
//
// The stack is synthetic but shaped like a real capture: two textured Lambertian + Blinn-Phong
// spheres on black, lit by N directional lights spread over the sphere (Fibonacci lattice) with
// per-light RGB intensities in [0.8, 1.2]. The weights are the pipeline's own (Voronoi cells,
// point integration, thesis normalisation) for a procedural sky, or for --envmap.
#include "stages/relight.h"

#include <fmt/format.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "artifacts/weights.h"
#include "base/error.h"
#include "bench/bench.h"
#include "io/image_io.h"
#include "math/blas.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stages/integrate.h"
#include "stages/relight.h"

namespace relight::bench {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// CPU seconds of the whole process (every thread), to tell contention from work.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;  // Linux reports kilobytes
}

std::string gigabytes(double bytes) { return fmt::format("{:.2f} GB", bytes / 1e9); }

struct RelightBenchOptions {
  int lights = 253;
  int width = 1312;
  int height = 864;
  int rotations = 360;
  std::string precision = "both";
  int loop_frames = 0;  // 0: all when the estimate is under loop_budget, else what fits
  double loop_budget = 120.0;
  int env_width = 512;
  std::string envmap;
  int blas_threads = 0;      // 0: the BLAS default
  double block_percent = 0;  // 0: stages::default_block_bytes
  int tile_pixels = 0;       // 0: relight_frames' default
  int threads = 0;           // 0: relight_frames' default (the BLAS's thread count)
  bool mask = true;          // the pipeline path uses the scene's object mask
};

/// The synthetic object: per pixel a unit normal (or none: background) and an RGB albedo.
struct Scene {
  int width = 0, height = 0;
  std::vector<float> normal;  // 3 per pixel; (0,0,0) for background
  std::vector<float> albedo;  // 3 per pixel
};

Scene make_scene(int w, int h) {
  Scene s;
  s.width = w;
  s.height = h;
  s.normal.assign(static_cast<std::size_t>(w) * h * 3, 0.0f);
  s.albedo.assign(static_cast<std::size_t>(w) * h * 3, 0.0f);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(-0.08f, 0.08f);
  struct Ball {
    double cx, cy, r;
    float base[3];
  };
  const double m = std::min(w, h);
  const Ball balls[2] = {{0.45 * w, 0.55 * h, 0.38 * m, {0.7f, 0.5f, 0.35f}},
                         {0.75 * w, 0.35 * h, 0.2 * m, {0.3f, 0.55f, 0.7f}}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t q = (static_cast<std::size_t>(y) * w + x) * 3;
      for (const Ball& b : balls) {  // the second ball is in front where they overlap
        const double u = (x + 0.5 - b.cx) / b.r, v = (b.cy - (y + 0.5)) / b.r;
        const double rr = u * u + v * v;
        if (rr >= 1.0) continue;
        s.normal[q] = static_cast<float>(u);
        s.normal[q + 1] = static_cast<float>(v);
        s.normal[q + 2] = static_cast<float>(std::sqrt(1.0 - rr));
        const float stripes = 0.15f * static_cast<float>(std::sin(18.0 * (u + 0.3 * v)));
        for (int c = 0; c < 3; ++c)
          s.albedo[q + c] = std::clamp(b.base[c] + stripes + noise(rng), 0.02f, 0.98f);
      }
    }
  return s;
}

/// Image `i` of the stack as a planar 3P row: I_i (rho / pi max(0, n.d) + ks (n.h)^32).
void render_light(const Scene& s, const math::Vec3& d, const std::array<double, 3>& intensity,
                  float* planar) {
  const std::size_t p = static_cast<std::size_t>(s.width) * s.height;
  const math::Vec3 hv = math::normalize(d + math::Vec3{0, 0, 1});
  const float dx = static_cast<float>(d.x), dy = static_cast<float>(d.y),
              dz = static_cast<float>(d.z);
  const float hx = static_cast<float>(hv.x), hy = static_cast<float>(hv.y),
              hz = static_cast<float>(hv.z);
  const float inv_pi = static_cast<float>(1.0 / math::kPi);
  const float in[3] = {static_cast<float>(intensity[0]), static_cast<float>(intensity[1]),
                       static_cast<float>(intensity[2])};
  for (std::size_t q = 0; q < p; ++q) {
    const float* n = &s.normal[q * 3];
    const float cosine = std::max(0.0f, n[0] * dx + n[1] * dy + n[2] * dz);
    float spec = std::max(0.0f, n[0] * hx + n[1] * hy + n[2] * hz);
    spec *= spec;  // ^2
    spec *= spec;  // ^4
    spec *= spec;  // ^8
    spec *= spec;  // ^16
    spec *= spec;  // ^32
    spec = cosine > 0.0f ? 0.25f * spec : 0.0f;
    for (int c = 0; c < 3; ++c)
      planar[c * p + q] = in[c] * (s.albedo[q * 3 + c] * inv_pi * cosine + spec);
  }
}

Image procedural_sky(int w, int h) {
  Image m(w, h, 3);
  const math::Vec3 sun = math::normalize({0.6, 0.5, 0.4});
  const math::Vec3 window = math::normalize({-0.8, 0.2, -0.3});
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      math::Vec3 d = math::latlong_pixel_direction(i, j, w, h);
      const double s = std::pow(std::max(0.0, math::dot(d, sun)), 200.0);
      const double win = std::pow(std::max(0.0, math::dot(d, window)), 20.0);
      const double sky = d.y > 0 ? 0.4 + 0.6 * d.y : 0.15;
      m.at(i, j, 0) = static_cast<float>(0.6 * sky + 300.0 * s + 3.0 * win);
      m.at(i, j, 1) = static_cast<float>(0.8 * sky + 280.0 * s + 2.0 * win);
      m.at(i, j, 2) = static_cast<float>(1.2 * sky + 240.0 * s + 0.8 * win);
    }
  return m;
}

std::vector<math::Vec3> fibonacci_lights(int n) {
  std::vector<math::Vec3> d;
  const double golden = math::kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - (i + 0.5) * 2.0 / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
    d.push_back({r * std::sin(golden * i), y, r * std::cos(golden * i)});
  }
  return d;
}

double relative_rmse(const float* a, const float* ref, std::size_t n) {
  double num = 0, den = 0;
  for (std::size_t q = 0; q < n; ++q) {
    const double e = static_cast<double>(a[q]) - ref[q];
    num += e * e;
    den += static_cast<double>(ref[q]) * ref[q];
  }
  return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

/// The object mask of the scene (1 where a sphere is): what a capture's object_mask is.
Image scene_mask(const Scene& s) {
  Image m(s.width, s.height, 1, 0.0f);
  for (std::size_t q = 0; q < m.pixel_count(); ++q)
    if (s.normal[q * 3] != 0.0f || s.normal[q * 3 + 1] != 0.0f || s.normal[q * 3 + 2] != 0.0f)
      m.data[q] = 1.0f;
  return m;
}

/// Kept frames are stored as every kSampleStride-th element (a uniform sample: the relative
/// RMSE between paths on it estimates the whole frames'), so keeping them adds little memory
/// to what is measured.
constexpr std::size_t kSampleStride = 7;
/// The checksum reads every kChecksumStride-th element of every frame (the sink of the
/// benchmark: cheap, so the paths' own work is what is timed).
constexpr std::size_t kChecksumStride = 1009;

/// One relighting path's measurements.
struct PathResult {
  bool ran = false;
  double wall = 0, cpu = 0;
  int done = 0;         // frames computed (the loop may do fewer, then extrapolates)
  double measured = 0;  // wall seconds of those frames
  double checksum = 0;  // sum of every kChecksumStride-th element of every computed frame
  std::vector<std::vector<float>> kept;  // the kept frames, sampled
};

std::vector<float> sample(const float* f, std::size_t n) {
  std::vector<float> out;
  out.reserve(n / kSampleStride + 1);
  for (std::size_t q = 0; q < n; q += kSampleStride) out.push_back(f[q]);
  return out;
}

/// The pipeline's path: stages::relight_frames over `view`.
PathResult run_gemm(const artifacts::StackView& view, const stages::FrameWeights& fw,
                    const stages::RelightTiling& tiling, const std::vector<int>& kept) {
  PathResult r;
  r.ran = true;
  r.kept.resize(kept.size());
  const std::size_t row = view.row_elements();
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  stages::relight_frames(view, fw, tiling, [&](int first, int count, const float* frames) {
    for (int b = 0; b < count; ++b) {
      const float* f = frames + static_cast<std::size_t>(b) * row;
      for (std::size_t q = 0; q < row; q += kChecksumStride) r.checksum += f[q];
      for (std::size_t s = 0; s < kept.size(); ++s)
        if (kept[s] == first + b) r.kept[s] = sample(f, row);
    }
  });
  r.wall = r.measured = seconds_since(t0);
  r.cpu = cpu_seconds() - c0;
  r.done = fw.frames;
  return r;
}

/// The baseline: stages::relight_frame_loop frame by frame, the kept frames first; when
/// `frames` is 0 and all frames are estimated to take longer than `budget`, as many as fit in
/// half of it, and the times are extrapolated to all frames.
PathResult run_loop(const artifacts::StackView& view, const stages::FrameWeights& fw,
                    const std::vector<int>& kept, int frames, double budget) {
  PathResult r;
  r.ran = true;
  r.kept.resize(kept.size());
  const std::size_t row = view.row_elements();
  std::vector<float> frame(row);
  std::vector<int> order = kept;
  for (int k = 0; k < fw.frames; ++k)
    if (std::find(kept.begin(), kept.end(), k) == kept.end()) order.push_back(k);
  int target = frames > 0 ? std::min(frames, fw.frames) : fw.frames;
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  for (int k : order) {
    if (r.done >= target) break;
    stages::relight_frame_loop(view, fw, k, frame.data());
    for (std::size_t q = 0; q < row; q += kChecksumStride) r.checksum += frame[q];
    for (std::size_t s = 0; s < kept.size(); ++s)
      if (kept[s] == k) r.kept[s] = sample(frame.data(), row);
    ++r.done;
    if (frames == 0 && r.done == 1) {
      const double per = seconds_since(t0);
      if (per * fw.frames > budget)
        target = std::max(static_cast<int>(kept.size()),
                          std::min(fw.frames, static_cast<int>(budget / 2 / per)));
    }
  }
  r.measured = seconds_since(t0);
  r.wall = r.measured * fw.frames / r.done;
  r.cpu = (cpu_seconds() - c0) * fw.frames / r.done;
  return r;
}

/// The worst relative RMSE between the kept frames of two paths.
double kept_difference(const PathResult& a, const PathResult& b) {
  double worst = 0;
  for (std::size_t s = 0; s < a.kept.size() && s < b.kept.size(); ++s)
    if (!a.kept[s].empty() && a.kept[s].size() == b.kept[s].size())
      worst = std::max(worst, relative_rmse(a.kept[s].data(), b.kept[s].data(), a.kept[s].size()));
  return worst;
}

/// Renders every light's image of `scene` into `stack` (compacting / rounding as it stores).
void fill_stack(artifacts::Stack& stack, const Scene& scene, const artifacts::LightSet& lights) {
  std::vector<float> planar(3 * static_cast<std::size_t>(scene.width) * scene.height);
  for (int i = 0; i < static_cast<int>(lights.directions.size()); ++i) {
    render_light(scene, lights.directions[i], lights.intensities[i], planar.data());
    stack.set_planar(i, planar.data());
  }
}

/// The process's resident memory now and its high-water mark (/proc/self/status VmRSS and
/// VmHWM), bytes; 0 where unreadable.
struct ProcMemory {
  double rss = 0, hwm = 0;
};

ProcMemory proc_memory() {
  ProcMemory m;
  std::ifstream f("/proc/self/status");
  std::string key;
  double kb = 0;
  std::string unit;
  while (f >> key) {
    if (key == "VmRSS:" && f >> kb >> unit) m.rss = kb * 1024.0;
    if (key == "VmHWM:" && f >> kb >> unit) m.hwm = kb * 1024.0;
  }
  return m;
}

/// Resets VmHWM to the current resident size (Linux >= 4.0); false when not allowed.
bool reset_high_water_mark() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.close();
  return static_cast<bool>(f);
}

/// One stack's runs: the pipeline path and the loop over the same stack, and the memory the
/// pipeline path took.
struct StackRun {
  std::string label;  // "compacted f16", "full images f32", ...
  io::DType dtype = io::DType::f32;
  bool compacted = false;
  double bytes = 0, build_seconds = 0;
  int per_block = 0;
  std::size_t tile = 0;
  int threads = 0;
  double rss_before_stack = 0;  // VmRSS before the stack was built (libraries, weights, ...)
  double rss_with_stack = 0;    // VmRSS with the stack built, before relighting
  double peak = 0;              // ru_maxrss after the pipeline path
  double hwm = 0;               // VmHWM after the pipeline path, reset before it
  bool hwm_reset = false;
  PathResult gemm, loop;
};

struct BenchContext {
  const RelightBenchOptions& o;
  const artifacts::LightSet& lights;
  const stages::FrameWeights& fw;
  const std::vector<std::uint32_t>& object;
  std::vector<int> kept;
};

stages::RelightTiling tiling_for(const RelightBenchOptions& o, const artifacts::StackView& v) {
  stages::RelightTiling t;
  if (o.block_percent > 0)
    t.block_bytes = std::max<std::size_t>(
        static_cast<std::size_t>(o.block_percent / 100.0 * static_cast<double>(v.bytes())),
        v.stored_row_elements() * 4);
  t.tile_pixels = static_cast<std::size_t>(o.tile_pixels);
  t.threads = o.threads;
  return t;
}

/// Builds the stack (the scene is made for it and dropped before relighting: the pipeline has
/// none), runs the pipeline path and, when `loop`, the loop over the same stack.
StackRun run_stack(const BenchContext& ctx, io::DType dtype, bool compacted, bool loop) {
  const RelightBenchOptions& o = ctx.o;
  StackRun r;
  r.dtype = dtype;
  r.compacted = compacted;
  r.label = fmt::format("{} {}", compacted ? "compacted" : "full images",
                        dtype == io::DType::f16 ? "f16" : "f32");
  // Hand the heap's free memory (the weights' cell maps, the scene of the mask) back to the
  // system first, as the relight stage does: the peak is then the stack's and relighting's.
  stages::release_free_heap();
  r.rss_before_stack = proc_memory().rss;
  const auto t0 = Clock::now();
  artifacts::Stack stack = artifacts::Stack::in_memory(
      o.lights, o.width, o.height, dtype, compacted ? ctx.object : std::vector<std::uint32_t>{});
  {
    const Scene scene = make_scene(o.width, o.height);
    fill_stack(stack, scene, ctx.lights);
  }
  r.build_seconds = seconds_since(t0);
  stages::release_free_heap();  // the scene and the building's buffers
  const artifacts::StackView view = stack.view();
  r.bytes = static_cast<double>(view.bytes());
  const stages::RelightTiling tiling = tiling_for(o, view);
  r.per_block = stages::frames_per_block(
      view, ctx.fw.frames,
      tiling.block_bytes > 0 ? tiling.block_bytes : stages::default_block_bytes(view));
  r.tile = tiling.tile_pixels > 0 ? tiling.tile_pixels : (dtype == io::DType::f16 ? 96 : 1024);
  r.threads = tiling.threads > 0 ? tiling.threads : math::blas_thread_count();
  r.hwm_reset = reset_high_water_mark();
  r.rss_with_stack = proc_memory().rss;
  r.gemm = run_gemm(view, ctx.fw, tiling, ctx.kept);
  r.peak = peak_rss_bytes();
  r.hwm = proc_memory().hwm;
  if (loop) r.loop = run_loop(view, ctx.fw, ctx.kept, o.loop_frames, o.loop_budget);
  return r;
}

int run(const RelightBenchOptions& o) {
  if (o.blas_threads > 0) math::set_blas_thread_count(o.blas_threads);
  const std::size_t p = static_cast<std::size_t>(o.width) * o.height;
  const ProcMemory at_start = proc_memory();

  // Lights, object mask, weights.
  artifacts::LightSet lights;
  lights.directions = fibonacci_lights(o.lights);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.8, 1.2);
  for (int i = 0; i < o.lights; ++i) lights.intensities.push_back({u(rng), u(rng), u(rng)});
  std::vector<std::uint32_t> object;
  if (o.mask)
    object = artifacts::object_pixels(scene_mask(make_scene(o.width, o.height)), "bench scene");
  const std::size_t object_count = object.size();

  auto t0 = Clock::now();
  Image env =
      o.envmap.empty() ? procedural_sky(o.env_width, o.env_width / 2) : io::read_image(o.envmap);
  if (env.channels != 3)
    fail("{}: expected an RGB env map, found {} channels", o.envmap, env.channels);
  if (env.width != o.env_width) env = math::resample_latlong(env, o.env_width, o.env_width / 2);
  std::vector<double> angles;
  for (int k = 0; k < o.rotations; ++k) angles.push_back(360.0 * k / o.rotations);
  const artifacts::Weights weights = stages::integrate_weights(env, lights, angles, {});
  const stages::FrameWeights fw = stages::frame_weights(weights, {});
  const double t_weights = seconds_since(t0);

  // Frames kept to compare the paths: first, middle, last.
  BenchContext ctx{o, lights, fw, object, {0, o.rotations / 2, o.rotations - 1}};
  ctx.kept.erase(std::unique(ctx.kept.begin(), ctx.kept.end()), ctx.kept.end());

  // The pipeline's path per precision on the compacted stack (f16 first: the smaller peak),
  // each with the loop over the same stack; then full images (the loop over them is the
  // issue's baseline) in single precision, or in the one precision asked for.
  const bool both = o.precision == "both";
  std::vector<io::DType> precisions;
  if (both || o.precision == "f16") precisions.push_back(io::DType::f16);
  if (both || o.precision == "f32") precisions.push_back(io::DType::f32);
  std::vector<StackRun> runs;
  if (o.mask)
    for (io::DType d : precisions) runs.push_back(run_stack(ctx, d, true, true));
  // f16 alone: its cost in accuracy needs the float frames of the same images.
  PathResult f32_reference;
  if (o.mask && o.precision == "f16")
    f32_reference = run_stack(ctx, io::DType::f32, true, false).gemm;
  const io::DType full_dtype = o.precision == "f16" ? io::DType::f16 : io::DType::f32;
  runs.push_back(run_stack(ctx, full_dtype, false, true));
  const StackRun& full = runs.back();
  const double peak_end = peak_rss_bytes();

  fmt::print(
      "bench relight: {} lights, {}x{} pixels, {} rotations, stack channel-planar N x 3P, {}\n",
      o.lights, o.width, o.height, o.rotations, math::blas_description());
  auto line = [](const std::string& label, const std::string& value) {
    fmt::print("  {:<56} {}\n", label, value);
  };
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) == 3)
    line("machine load (1-min average, at the end)",
         fmt::format("{:9.2f}   on {} CPUs: wall times above ~1 load per CPU include waiting",
                     load[0], std::thread::hardware_concurrency()));
  if (o.mask)
    line("object mask (the scene's spheres)",
         fmt::format("{:9.1f}%  of the pixels ({} of {})", 100.0 * object_count / p, object_count,
                     p));
  line(fmt::format("weights, {} rotations of a {}x{} map", o.rotations, env.width, env.height),
       fmt::format("{:9.2f} s   (Voronoi cells + point integration, rotating the directions)",
                   t_weights));
  for (const StackRun& r : runs)
    line(fmt::format("stack, {}", r.label),
         fmt::format("{:>9}   built in {:.2f} s", gigabytes(r.bytes), r.build_seconds));
  line("path", fmt::format("{:>9}   {:>10}   {:>9}", "wall (s)", "frames/s", "CPU (s)"));
  auto path_line = [&](const std::string& label, const PathResult& r) {
    const std::string extrapolated =
        r.done < o.rotations ? fmt::format("   (extrapolated: {} of {} frames took {:.2f} s)",
                                           r.done, o.rotations, r.measured)
                             : std::string();
    line(label, fmt::format("{:9.2f}   {:10.2f}   {:9.2f}{}", r.wall, o.rotations / r.wall, r.cpu,
                            extrapolated));
  };
  for (const StackRun& r : runs)
    path_line(fmt::format("gemm, {} ({} frames/block, {}-px tiles, {} thr){}", r.label, r.per_block,
                          r.tile, r.threads, r.compacted ? ": PIPELINE" : ""),
              r.gemm);
  for (const StackRun& r : runs)
    path_line(fmt::format("loop, {}, 1 thread{}", r.label, &r == &full ? ": BASELINE" : ""),
              r.loop);
  auto ratio = [&](const std::string& label, const PathResult& loop, const PathResult& gemm) {
    line(label, fmt::format("{:9.1f}x wall, {:.1f}x CPU time", loop.wall / gemm.wall,
                            loop.cpu / gemm.cpu));
  };
  for (const StackRun& r : runs)
    if (r.compacted)
      ratio(fmt::format("speed-up: loop {} / gemm {}", full.label, r.label), full.loop, r.gemm);
  for (const StackRun& r : runs)
    ratio(fmt::format("speed-up like for like: loop / gemm, {}", r.label), r.loop, r.gemm);
  line("process before any stack (VmRSS)",
       fmt::format("{:>9}   (at start {}: libraries; then lights, weights, mask)",
                   gigabytes(runs.front().rss_before_stack), gigabytes(at_start.rss)));
  for (const StackRun& r : runs) {
    if (!r.compacted && o.mask) continue;
    const std::string st = r.dtype == io::DType::f16 ? "f16" : "f32";
    line(fmt::format("peak memory, pipeline path, {} (ru_maxrss)", r.label),
         fmt::format("{:>9} = {:.2f} x the stack ({}, {})", gigabytes(r.peak), r.peak / r.bytes,
                     gigabytes(r.bytes), st));
    if (r.hwm > 0)
      line(fmt::format("  VmHWM during the path{}", r.hwm_reset ? " (reset before it)" : ""),
           fmt::format("{:>9} = {:.2f} x the stack; relighting's own: {} above the {} held before",
                       gigabytes(r.hwm), r.hwm / r.bytes, gigabytes(r.hwm - r.rss_with_stack),
                       gigabytes(r.rss_with_stack)));
  }
  line("peak memory, whole bench (every stack in turn)", fmt::format("{:>9}", gigabytes(peak_end)));
  std::vector<std::string> diffs;
  for (const StackRun& r : runs)
    diffs.push_back(fmt::format("{} gemm/loop {:.2e}", r.label, kept_difference(r.gemm, r.loop)));
  const StackRun* f32c = nullptr;
  const StackRun* f16c = nullptr;
  for (const StackRun& r : runs) {
    if (r.compacted && r.dtype == io::DType::f32) f32c = &r;
    if (r.compacted && r.dtype == io::DType::f16) f16c = &r;
  }
  if (f32c && full.dtype == io::DType::f32)
    diffs.push_back(
        fmt::format("compacted/full gemm f32 {:.2e}", kept_difference(f32c->gemm, full.gemm)));
  line(fmt::format("relative RMSE between paths (frames {}, every {}th value)",
                   fmt::join(ctx.kept, ", "), kSampleStride),
       fmt::format("{}", fmt::join(diffs, ", ")));
  if (f16c) {
    const PathResult& ref = f32c ? f32c->gemm : f32_reference;
    line("f16 storage cost, relative RMSE",
         fmt::format("{:9.2e}   (f16 pipeline frames vs f32 pipeline frames, same images)",
                     kept_difference(f16c->gemm, ref)));
  } else if (full.dtype == io::DType::f16 && !o.mask) {
    line("f16 storage cost", "not measured with --no-mask --precision f16");
  }
  std::vector<std::string> sums;
  for (const StackRun& r : runs) sums.push_back(fmt::format("{} {:.6g}", r.label, r.gemm.checksum));
  line("checksums (gemm paths)", fmt::format("{}", fmt::join(sums, ", ")));
  return 0;
}

}  // namespace

int relight_bench(const BenchArgs& args) {
  RelightBenchOptions o;
  CLI::App app{
      "Light-stage relighting: all rotations as tiled BLAS products per colour plane (the "
      "pipeline's path) vs the straightforward per-frame loop over images, in one run, for "
      "f16 and f32 stacks.",
      "relight-pipeline bench relight"};
  app.add_option("--lights", o.lights, "Number of lights (images)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--width", o.width, "Image width, pixels")
      ->check(CLI::Range(1, 1 << 15))
      ->capture_default_str();
  app.add_option("--height", o.height, "Image height, pixels")
      ->check(CLI::Range(1, 1 << 15))
      ->capture_default_str();
  app.add_option("--rotations", o.rotations, "Rotations of the env map (frames)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--precision", o.precision,
                 "Stack storage: both (f16 and f32 compacted stacks, full images in f32), f32 or "
                 "f16")
      ->check(CLI::IsMember({"both", "f32", "f16"}))
      ->capture_default_str();
  app.add_option("--loop-frames", o.loop_frames,
                 "Frames the loop baseline computes (0: all, unless that is estimated to take "
                 "longer than --loop-budget; then as many as fit in half of it, extrapolated)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--loop-budget", o.loop_budget, "Seconds the loop baseline may take")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  app.add_option("--env-width", o.env_width, "Working width of the env map (height = width/2)")
      ->check(CLI::Range(8, 8192))
      ->capture_default_str();
  app.add_option("--envmap", o.envmap, "Lat-long env map (default: a procedural sky with a sun)");
  app.add_option("--blas-threads", o.blas_threads, "BLAS threads (0: OpenBLAS's default)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  app.add_option("--block-percent", o.block_percent,
                 "Frames per product as a share of the stack's bytes, percent (0: the "
                 "pipeline's default, 15)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_option("--tile-pixels", o.tile_pixels,
                 "Stored pixels per tile of the product (0: the pipeline's default, 96 for f16, "
                 "1024 for f32)")
      ->check(CLI::Range(0, 1 << 24))
      ->capture_default_str();
  app.add_option("--threads", o.threads,
                 "Worker threads of the tiled product (0: the pipeline's default, the BLAS's "
                 "thread count)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  bool no_mask = false;
  app.add_flag("--no-mask", no_mask,
               "Relight full images only (no compacted stack): what a capture without an "
               "object mask runs");
  const int rc = parse_bench_args(app, args);
  o.mask = !no_mask;
  if (rc >= 0) return rc;
  if (o.env_width % 2 != 0) fail("bench relight: --env-width must be even, found {}", o.env_width);
  return run(o);
}

}  // namespace relight::bench
