// `relight-pipeline bench relight`: relights a light-stage-sized stack for every rotation of an
// env map in one run (a) as blocked BLAS matrix products (stages::relight_frames, the
// pipeline's path) and (b) by the straightforward per-frame loop over images
// (stages::relight_frame_loop), each on the compacted stack (the object mask's pixels only,
// what the pipeline stores for a capture with an object_mask) and on full images, and prints
// the times, the ratios (against the loop over full images, the baseline, and like
// for like), frames per second, peak memory against the stack's size and, for a half stack,
// what half precision costs.
//
// The stack is synthetic but shaped like a real capture: two textured Lambertian + Blinn-Phong
// spheres on black, lit by N directional lights spread over the sphere (Fibonacci lattice) with
// per-light RGB intensities in [0.8, 1.2]. The weights are the pipeline's own (Voronoi cells,
// point integration, thesis normalisation) for a procedural sky, or for --envmap.
#include <fmt/format.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "base/error.h"
#include "cli/verb_bench.h"
#include "io/image_io.h"
#include "math/blas.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stages/integrate.h"
#include "stages/relight.h"
#include "stages/stack.h"

namespace relight::cli {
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
  std::string precision = "f32";
  int loop_frames = 0;  // 0: all when the estimate is under loop_budget, else what fits
  double loop_budget = 120.0;
  int env_width = 512;
  std::string envmap;
  int blas_threads = 0;      // 0: the BLAS default
  double block_percent = 0;  // 0: stages::default_block_bytes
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

/// One relighting path's measurements.
struct PathResult {
  double wall = 0, cpu = 0;
  int done = 0;         // frames computed (the loop may do fewer, then extrapolates)
  double measured = 0;  // wall seconds of those frames
  double checksum = 0;  // sum of every 97th element of every computed frame
  std::vector<std::vector<float>> kept;  // the kept frames, full planar
};

/// The pipeline's path: stages::relight_frames over `view`.
PathResult run_gemm(const stages::StackView& view, const stages::FrameWeights& fw,
                    std::size_t block, const std::vector<int>& kept) {
  PathResult r;
  r.kept.resize(kept.size());
  const std::size_t row = view.row_elements();
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  stages::relight_frames(view, fw, block, [&](int first, int count, const float* frames) {
    for (int b = 0; b < count; ++b) {
      const float* f = frames + static_cast<std::size_t>(b) * row;
      for (std::size_t q = 0; q < row; q += 97) r.checksum += f[q];
      for (std::size_t s = 0; s < kept.size(); ++s)
        if (kept[s] == first + b) r.kept[s].assign(f, f + row);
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
PathResult run_loop(const stages::StackView& view, const stages::FrameWeights& fw,
                    const std::vector<int>& kept, int frames, double budget) {
  PathResult r;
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
    for (std::size_t q = 0; q < row; q += 97) r.checksum += frame[q];
    for (std::size_t s = 0; s < kept.size(); ++s)
      if (kept[s] == k) r.kept[s] = frame;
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
  for (std::size_t s = 0; s < a.kept.size(); ++s)
    if (!a.kept[s].empty() && !b.kept[s].empty())
      worst = std::max(worst, relative_rmse(a.kept[s].data(), b.kept[s].data(), a.kept[s].size()));
  return worst;
}

/// Renders every light's image of `scene` into `stack` (compacting / rounding as it stores).
void fill_stack(stages::Stack& stack, const Scene& scene, const stages::LightSet& lights) {
  std::vector<float> planar(3 * static_cast<std::size_t>(scene.width) * scene.height);
  for (int i = 0; i < static_cast<int>(lights.directions.size()); ++i) {
    render_light(scene, lights.directions[i], lights.intensities[i], planar.data());
    stack.set_planar(i, planar.data());
  }
}

int run(const RelightBenchOptions& o) {
  if (o.blas_threads > 0) math::set_blas_thread_count(o.blas_threads);
  const io::DType dtype = o.precision == "f16" ? io::DType::f16 : io::DType::f32;
  const std::size_t p = static_cast<std::size_t>(o.width) * o.height;
  const std::size_t row = 3 * p;

  // Lights, scene, object mask, weights.
  stages::LightSet lights;
  lights.directions = fibonacci_lights(o.lights);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.8, 1.2);
  for (int i = 0; i < o.lights; ++i) lights.intensities.push_back({u(rng), u(rng), u(rng)});
  const Scene scene = make_scene(o.width, o.height);
  std::vector<std::uint32_t> object = stages::object_pixels(scene_mask(scene), "bench scene");
  const std::size_t object_count = object.size();

  auto t0 = Clock::now();
  Image env =
      o.envmap.empty() ? procedural_sky(o.env_width, o.env_width / 2) : io::read_image(o.envmap);
  if (env.channels != 3)
    fail("{}: expected an RGB env map, found {} channels", o.envmap, env.channels);
  if (env.width != o.env_width) env = math::resample_latlong(env, o.env_width, o.env_width / 2);
  std::vector<double> angles;
  for (int k = 0; k < o.rotations; ++k) angles.push_back(360.0 * k / o.rotations);
  const stages::Weights weights = stages::integrate_weights(env, lights, angles, {});
  const stages::FrameWeights fw = stages::frame_weights(weights, {});
  const double t_weights = seconds_since(t0);

  // Frames kept to compare the paths: first, middle, last.
  std::vector<int> kept = {0, o.rotations / 2, o.rotations - 1};
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  auto block_for = [&](const stages::StackView& v) {
    return o.block_percent > 0
               ? std::max<std::size_t>(static_cast<std::size_t>(o.block_percent / 100.0 *
                                                                static_cast<double>(v.bytes())),
                                       v.stored_row_elements() * 4)
               : stages::default_block_bytes(v);
  };
  auto frames_per_block = [&](const stages::StackView& v) {
    return static_cast<int>(std::clamp<std::size_t>(block_for(v) / (v.stored_row_elements() * 4), 1,
                                                    static_cast<std::size_t>(o.rotations)));
  };

  // (1) The pipeline's path on the compacted stack (object pixels only), then the loop over
  // the same pixels. The peak memory of the pipeline's path is read before anything else big
  // exists.
  double t_stack_masked = 0, peak_masked = 0, masked_bytes = 0;
  // What the process holds before any stack: libraries, the scene, the weights.
  const double peak_before = peak_rss_bytes();
  int per_block_masked = 0;
  PathResult gemm_masked, loop_masked;
  if (o.mask) {
    t0 = Clock::now();
    stages::Stack stack = stages::Stack::in_memory(o.lights, o.width, o.height, dtype, object);
    fill_stack(stack, scene, lights);
    t_stack_masked = seconds_since(t0);
    const stages::StackView view = stack.view();
    masked_bytes = static_cast<double>(view.bytes());
    per_block_masked = frames_per_block(view);
    gemm_masked = run_gemm(view, fw, block_for(view), kept);
    peak_masked = peak_rss_bytes();
    loop_masked = run_loop(view, fw, kept, o.loop_frames, o.loop_budget);
  }
  object.clear();
  object.shrink_to_fit();

  // (2) Full images: the matrix product without the mask, and the loop the issue compares
  // with (every pixel of every image, per frame).
  t0 = Clock::now();
  stages::Stack full = stages::Stack::in_memory(o.lights, o.width, o.height, dtype);
  fill_stack(full, scene, lights);
  const double t_stack_full = seconds_since(t0);
  const stages::StackView fview = full.view();
  const double full_bytes = static_cast<double>(fview.bytes());
  const int per_block_full = frames_per_block(fview);
  PathResult gemm_full = run_gemm(fview, fw, block_for(fview), kept);
  const double peak_after_full_gemm = peak_rss_bytes();
  PathResult loop_full = run_loop(fview, fw, kept, o.loop_frames, o.loop_budget);

  // Half precision: what storing the stack as half costs, against float frames computed from
  // the unrounded images.
  double f16_error = -1;
  if (dtype == io::DType::f16) {
    std::vector<std::vector<double>> ref(kept.size(), std::vector<double>(row, 0.0));
    std::vector<float> planar(row);
    for (int i = 0; i < o.lights; ++i) {
      render_light(scene, lights.directions[i], lights.intensities[i], planar.data());
      for (std::size_t s = 0; s < kept.size(); ++s)
        for (int c = 0; c < 3; ++c) {
          const double w = fw.plane[c][static_cast<std::size_t>(kept[s]) * o.lights + i];
          for (std::size_t q = 0; q < p; ++q) ref[s][c * p + q] += w * planar[c * p + q];
        }
    }
    const PathResult& pipeline = o.mask ? gemm_masked : gemm_full;
    double worst = 0;
    for (std::size_t s = 0; s < kept.size(); ++s) {
      std::vector<float> r(ref[s].begin(), ref[s].end());
      worst = std::max(worst, relative_rmse(pipeline.kept[s].data(), r.data(), row));
    }
    f16_error = worst;
  }

  const double peak_end = peak_rss_bytes();
  fmt::print(
      "bench relight: {} lights, {}x{} pixels, {} rotations, {} stack (channel-planar N x 3P), "
      "{}\n",
      o.lights, o.width, o.height, o.rotations, o.precision, math::blas_description());
  auto line = [](const std::string& label, const std::string& value) {
    fmt::print("  {:<50} {}\n", label, value);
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
  if (o.mask)
    line("stack, compacted (object pixels only)",
         fmt::format("{:>9}   built in {:.2f} s", gigabytes(masked_bytes), t_stack_masked));
  line("stack, full images",
       fmt::format("{:>9}   built in {:.2f} s", gigabytes(full_bytes), t_stack_full));
  line("path", fmt::format("{:>9}   {:>10}   {:>9}", "wall (s)", "frames/s", "CPU (s)"));
  auto path_line = [&](const std::string& label, const PathResult& r) {
    const std::string extrapolated =
        r.done < o.rotations ? fmt::format("   (extrapolated: {} of {} frames took {:.2f} s)",
                                           r.done, o.rotations, r.measured)
                             : std::string();
    line(label, fmt::format("{:9.2f}   {:10.2f}   {:9.2f}{}", r.wall, o.rotations / r.wall, r.cpu,
                            extrapolated));
  };
  if (o.mask)
    path_line(fmt::format("gemm, compacted stack ({} frames/block): PIPELINE", per_block_masked),
              gemm_masked);
  path_line(fmt::format("gemm, full images ({} frames/block)", per_block_full), gemm_full);
  if (o.mask) path_line("loop, compacted stack, 1 thread", loop_masked);
  path_line("loop, full images, 1 thread: BASELINE", loop_full);
  auto ratio = [&](const std::string& label, const PathResult& loop, const PathResult& gemm) {
    line(label, fmt::format("{:9.1f}x wall, {:.1f}x CPU time", loop.wall / gemm.wall,
                            loop.cpu / gemm.cpu));
  };
  if (o.mask) {
    ratio("speed-up: loop full images / gemm compacted", loop_full, gemm_masked);
    ratio("speed-up like for like: loop / gemm, compacted", loop_masked, gemm_masked);
  }
  ratio("speed-up like for like: loop / gemm, full images", loop_full, gemm_full);
  const double peak_path = o.mask ? peak_masked : peak_after_full_gemm;
  const double path_bytes = o.mask ? masked_bytes : full_bytes;
  line("peak memory, pipeline path (ru_maxrss)",
       fmt::format("{:>9} = {:.2f} x the {}stack ({}, {})", gigabytes(peak_path),
                   peak_path / path_bytes, o.mask ? "compacted " : "", gigabytes(path_bytes),
                   o.precision));
  line("  of which above the process before the stack",
       fmt::format("{:>9} = {:.2f} x the stack   (before: {} for libraries, scene, weights)",
                   gigabytes(peak_path - peak_before), (peak_path - peak_before) / path_bytes,
                   gigabytes(peak_before)));
  line("peak memory, whole bench (both stacks)", fmt::format("{:>9}", gigabytes(peak_end)));
  std::vector<std::string> diffs;
  if (o.mask) {
    diffs.push_back(
        fmt::format("compacted gemm/loop {:.2e}", kept_difference(gemm_masked, loop_masked)));
    diffs.push_back(
        fmt::format("compacted/full gemm {:.2e}", kept_difference(gemm_masked, gemm_full)));
  }
  diffs.push_back(fmt::format("full gemm/loop {:.2e}", kept_difference(gemm_full, loop_full)));
  line(fmt::format("relative RMSE between paths (frames {})", fmt::join(kept, ", ")),
       fmt::format("{}", fmt::join(diffs, ", ")));
  if (f16_error >= 0)
    line("f16 storage cost, relative RMSE",
         fmt::format("{:9.2e}   (pipeline path vs f32 frames of the unrounded images)", f16_error));
  line("checksums (pipeline, full gemm)",
       fmt::format("{:.6g}, {:.6g}", (o.mask ? gemm_masked : gemm_full).checksum,
                   gemm_full.checksum));
  return 0;
}

}  // namespace

int bench_relight(const BenchArgs& args) {
  RelightBenchOptions o;
  CLI::App app{
      "Light-stage relighting: all rotations as one blocked BLAS product per colour "
      "plane vs the straightforward per-frame loop over images, in one run.",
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
  app.add_option("--precision", o.precision, "Stack storage: f32 or f16")
      ->check(CLI::IsMember({"f32", "f16"}))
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

}  // namespace relight::cli
