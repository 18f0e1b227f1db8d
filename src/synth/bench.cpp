#include "synth/bench.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "base/error.h"
#include "math/blas.h"
#include "synth/raster.h"
#include "synth/scene.h"
#include "synth/shading.h"

namespace relight::synth {
namespace {

template <typename F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

SynthBenchResult run_synth_bench(const SynthBenchOptions& o) {
  if (o.size < 8 || o.size > 4096) fail("synth bench --size: expected 8..4096, found {}", o.size);
  if (o.env_width < 8 || o.env_width > 4096 || o.env_width % 2 != 0) {
    fail("synth bench --env-width: expected an even width 8..4096, found {}", o.env_width);
  }
  if (o.grid_size < 8 || o.grid_size > 2048) {
    fail("synth bench --grid: expected 8..2048, found {}", o.grid_size);
  }
  Scene scene = default_scene();
  scene.width = scene.height = o.size;
  const Image map = make_envmap(o.env, o.env_width);
  SynthBenchResult r;
  r.options = o;
  Image brute, fast;
  // Both timings include ray casting and env preparation: what a truth image costs.
  r.brute_seconds = seconds([&] {
    const SurfaceBuffer s = cast_scene(scene);
    const EnvLighting env(map, 0.0, "bench env");
    EnvShadeOptions so;
    so.method = EnvMethod::exact;
    brute = shade_env(s, env, so);
  });
  r.fast_seconds = seconds([&] {
    const SurfaceBuffer s = cast_scene(scene);
    const EnvLighting env(map, 0.0, "bench env");
    EnvShadeOptions so;
    so.method = EnvMethod::grid;
    so.grid_size = o.grid_size;
    fast = shade_env(s, env, so);
  });
  const SurfaceBuffer s = cast_scene(scene);
  r.env_directions = EnvLighting(map, 0.0, "bench env").count();
  double peak = 0.0;
  for (std::size_t p = 0; p < s.pixel_count(); ++p) {
    if (!s.hit(p)) continue;
    ++r.object_pixels;
    for (int c = 0; c < 3; ++c) peak = std::max(peak, static_cast<double>(brute.data[3 * p + c]));
  }
  double sum2 = 0.0;
  for (std::size_t p = 0; p < s.pixel_count(); ++p) {
    if (!s.hit(p)) continue;
    for (int c = 0; c < 3; ++c) {
      const double b = brute.data[3 * p + c], f = fast.data[3 * p + c];
      const double e = std::abs(f - b);
      r.max_error = std::max(r.max_error, e);
      sum2 += e * e;
      if (b > 0.01 * peak) r.max_relative = std::max(r.max_relative, e / b);
    }
  }
  if (peak > 0.0) {
    r.max_error /= peak;
    r.rms_error = std::sqrt(sum2 / std::max(1, 3 * r.object_pixels)) / peak;
  }
  return r;
}

std::string SynthBenchResult::table() const {
  std::string t;
  t += fmt::format(
      "synth render: {}x{} egg ({} object pixels), env {} {}x{} ({} directions), "
      "BLAS threads {}\n",
      options.size, options.size, object_pixels,
      env_kind_names()[static_cast<std::size_t>(options.env)], options.env_width,
      options.env_width / 2, env_directions, math::blas_thread_count());
  t += fmt::format("  {:<28} {:>10}\n", "method", "seconds");
  t += fmt::format("  {:<28} {:>10.3f}\n", "brute force (per pixel)", brute_seconds);
  t += fmt::format("  {:<28} {:>10.3f}\n",
                   fmt::format("normal grid {}x{}", options.grid_size, options.grid_size),
                   fast_seconds);
  t += fmt::format("  ratio brute/fast: {:.1f}x\n",
                   fast_seconds > 0 ? brute_seconds / fast_seconds : 0.0);
  t += fmt::format(
      "  error of the grid vs brute force: max {:.2e}, rms {:.2e} (of the peak radiance), "
      "max relative {:.2e} (where > 1% of peak)\n",
      max_error, rms_error, max_relative);
  return t;
}

}  // namespace relight::synth
