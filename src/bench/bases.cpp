// `relight-pipeline bench bases`: per lighting model, the cost of relighting one capture
// under an env map for every rotation, against the Voronoi path on the same stack: fit time
// (none for Voronoi), the weights (Voronoi: cells + integration; a basis: the env-map
// projection of every rotation), the relight product (relight_frames, frames discarded), the
// bytes the product streams (the stack, or the J coefficient planes) and the process's peak
// RSS after each model (getrusage: it never decreases, so models run cheapest-first after
// Voronoi and the column is an upper bound). The stack is a synthetic sphere (Lambertian +
// Blinn-Phong, one albedo texture) under N lights spread over the upper hemisphere.
#include <fmt/format.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "bench/bench.h"
#include "math/basis_projection.h"
#include "math/lambertian.h"
#include "math/latlong.h"
#include "math/rbf.h"
#include "math/sphere.h"
#include "stages/basis_fit.h"
#include "stages/integrate.h"
#include "stages/relight.h"
#include "stages/voronoi.h"

namespace relight::bench {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
double peak_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

artifacts::LightSet hemisphere_lights(int n) {
  artifacts::LightSet s;
  const double golden = math::kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 0.05 + 0.95 * (i + 0.5) / n;
    const double r = std::sqrt(1 - z * z);
    s.directions.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
    s.intensities.push_back({1.0, 1.0, 1.0});
  }
  return s;
}

artifacts::Stack sphere_stack(const artifacts::LightSet& lights, int w, int h) {
  std::vector<std::uint32_t> idx;
  std::vector<math::Vec3> normals;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (x + 0.5) / w * 2 - 1, v = 1 - (y + 0.5) / h * 2;
      if (u * u + v * v >= 1) continue;
      idx.push_back(static_cast<std::uint32_t>(y * w + x));
      normals.push_back({u, v, std::sqrt(1 - u * u - v * v)});
    }
  artifacts::Stack st = artifacts::Stack::in_memory(static_cast<int>(lights.directions.size()), w,
                                                    h, io::DType::f32, idx);
  const std::size_t s = idx.size();
  for (std::size_t i = 0; i < lights.directions.size(); ++i) {
    float* row = st.f32_row(static_cast<int>(i));
    const math::Vec3 l = lights.directions[i];
    const math::Vec3 half = math::normalize(l + math::Vec3{0, 0, 1});
    for (std::size_t q = 0; q < s; ++q) {
      const math::Vec3 n = normals[q];
      const double diffuse = std::max(0.0, math::dot(n, l));
      const double spec = diffuse > 0 ? 0.3 * std::pow(std::max(0.0, math::dot(n, half)), 40) : 0;
      const double tex = 0.5 + 0.4 * std::sin(20 * n.x) * std::cos(17 * n.y);
      for (int c = 0; c < 3; ++c)
        row[c * s + q] = static_cast<float>(tex * (0.6 + 0.2 * c) * diffuse + spec);
    }
  }
  return st;
}

Image sky(int w, int h) {
  Image env(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const math::Vec3 d = math::latlong_pixel_direction(x, y, w, h);
      const math::Vec3 sun = math::normalize(math::Vec3{0.5, 0.6, 0.4});
      const double v =
          0.2 + 0.8 * std::max(0.0, d.y) + 50 * std::pow(std::max(0.0, math::dot(d, sun)), 200);
      for (int c = 0; c < 3; ++c) env.at(x, y, c) = static_cast<float>(v * (0.8 + 0.1 * c));
    }
  return env;
}

double consume(const artifacts::StackView& v, const stages::FrameWeights& fw) {
  double sum = 0;
  stages::relight_frames(v, fw, stages::default_block_bytes(v),
                         [&](int, int count, const float* f) {
                           for (int b = 0; b < count; ++b)
                             sum += f[static_cast<std::size_t>(b) * v.row_elements()];
                         });
  return sum;
}

stages::FrameWeights weights_of(const std::vector<math::ProjectedLight>& p, int terms) {
  stages::FrameWeights fw;
  fw.frames = static_cast<int>(p.size());
  fw.lights = terms;
  for (auto& pl : fw.plane) pl.assign(static_cast<std::size_t>(fw.frames) * terms, 0.0f);
  for (int k = 0; k < fw.frames; ++k) {
    fw.scale.push_back(1.0 / p[k].alpha);
    for (int j = 0; j < terms; ++j)
      for (int c = 0; c < 3; ++c)
        fw.plane[c][static_cast<std::size_t>(k) * terms + j] =
            static_cast<float>(p[k].weights[j * 3 + c] / p[k].alpha);
  }
  return fw;
}

}  // namespace

int bases_bench(const BenchArgs& args) {
  CLI::App app{"Fitted lighting bases vs the Voronoi path: fit, weights, relight, memory"};
  int lights = 253, size = 512, rotations = 72, env_width = 128;
  app.add_option("--lights", lights, "Lights (upper hemisphere)")->check(CLI::Range(6, 4096));
  app.add_option("--size", size, "Image width = height")->check(CLI::Range(16, 8192));
  app.add_option("--rotations", rotations, "Rotations of the env map")->check(CLI::Range(1, 3600));
  app.add_option("--env-width", env_width, "Working env-map width")->check(CLI::Range(16, 4096));
  if (const int rc = parse_bench_args(app, args); rc >= 0) return rc;
  const artifacts::LightSet ls = hemisphere_lights(lights);
  const artifacts::Stack stack = sphere_stack(ls, size, size);
  const artifacts::StackView sv = stack.view();
  const Image env = sky(env_width, env_width / 2);
  std::vector<double> angles_deg, angles;
  for (int k = 0; k < rotations; ++k) {
    angles_deg.push_back(360.0 * k / rotations);
    angles.push_back(angles_deg.back() * math::kPi / 180.0);
  }
  fmt::print("bench bases: {} lights, {}x{} ({} object pixels), {} rotations, env {}x{}\n", lights,
             size, size, sv.stored_pixels(), rotations, env.width, env.height);
  fmt::print("{:<11} {:>5} {:>8} {:>10} {:>10} {:>10} {:>12} {:>9}\n", "model", "J", "fit s",
             "weights s", "relight s", "total s", "operand MB", "peak MB");
  double voronoi_total = 0;
  {
    auto t0 = Clock::now();
    const auto cells = stages::voronoi_cells(ls.directions, env.width, env.height);
    const auto w = stages::integrate_weights(env, ls, angles_deg, {}, &cells);
    const double tw = since(t0);
    t0 = Clock::now();
    const double sink = consume(sv, stages::frame_weights(w, {}));
    const double tr = since(t0);
    voronoi_total = tw + tr;
    fmt::print("{:<11} {:>5} {:>8} {:>10.3f} {:>10.3f} {:>10.3f} {:>12.1f} {:>9.0f}{}\n", "voronoi",
               lights, "-", tw, tr, voronoi_total, sv.bytes() / 1e6, peak_mb(),
               std::isfinite(sink) ? "" : " (!)");
  }
  std::vector<math::LightBasis> models(4);
  models[0].model = math::BasisModel::lambertian;
  models[1].model = math::BasisModel::ptm;
  models[2].model = math::BasisModel::hsh;
  models[2].order = 2;
  models[3].model = math::BasisModel::rbf;
  models[3].centres = ls.directions;
  models[3].sigma = math::rbf_default_sigma(ls.directions);
  for (const auto& basis : models) {
    auto t0 = Clock::now();
    artifacts::Stack coef = basis.model == math::BasisModel::lambertian
                                ? stages::fit_lambertian_basis(sv, ls, {})
                                : stages::fit_linear_basis(sv, ls, basis, 1e-3, "bench bases");
    artifacts::Stack planes = basis.model == math::BasisModel::lambertian
                                  ? stages::lambertian_relight_planes(coef.view())
                                  : artifacts::Stack();
    const double tf = since(t0);
    const artifacts::StackView cv =
        basis.model == math::BasisModel::lambertian ? planes.view() : coef.view();
    t0 = Clock::now();
    const auto p = math::project_envmap(env, angles, basis, ls.directions, ls.intensities,
                                        math::OutsideLight::nearest);
    const double tw = since(t0);
    t0 = Clock::now();
    const double sink = consume(cv, weights_of(p, cv.images));
    const double tr = since(t0);
    fmt::print("{:<11} {:>5} {:>8.3f} {:>10.3f} {:>10.3f} {:>10.3f} {:>12.1f} {:>9.0f}{}\n",
               basis.name(), cv.images, tf, tw, tr, tw + tr, cv.bytes() / 1e6, peak_mb(),
               std::isfinite(sink) ? "" : " (!)");
  }
  fmt::print("total = weights + relight (the fit runs once per capture); Voronoi total {:.3f} s\n",
             voronoi_total);
  return 0;
}

}  // namespace relight::bench
