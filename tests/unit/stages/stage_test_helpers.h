#pragma once
// Shared fixtures of the light-stage unit tests: light sets, small env maps, closed-form
// Lambertian stacks (a directional light of intensity I on a Lambertian pixel of albedo rho
// and normal n gives radiance I rho / pi max(0, n . d)).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "artifacts/directions.h"
#include "artifacts/stack.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stages/light_directions.h"
#include "stages/relight.h"

namespace ls_test {

using relight::Image;
using relight::math::Vec3;

/// N roughly uniform directions (Fibonacci sphere), rotated by `twist` radians about y.
inline std::vector<Vec3> fibonacci_directions(int n, double twist = 0.3) {
  std::vector<Vec3> d;
  const double golden = relight::math::kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    double y = 1.0 - (i + 0.5) * 2.0 / n;
    double r = std::sqrt(1.0 - y * y);
    double a = golden * i + twist;
    d.push_back({r * std::sin(a), y, r * std::cos(a)});
  }
  return d;
}

inline relight::artifacts::LightSet light_set(const std::vector<Vec3>& dirs,
                                              std::vector<std::array<double, 3>> intensities = {}) {
  relight::artifacts::LightSet s;
  s.directions = dirs;
  s.intensities = intensities.empty()
                      ? std::vector<std::array<double, 3>>(dirs.size(), {1.0, 1.0, 1.0})
                      : std::move(intensities);
  return s;
}

/// A smooth coloured sky: a base, a bright lobe toward `sun` and a horizon band.
inline Image smooth_env(int w, int h, Vec3 sun = {0.5, 0.6, 0.62}) {
  Image m(w, h, 3);
  sun = relight::math::normalize(sun);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      Vec3 d = relight::math::latlong_pixel_direction(i, j, w, h);
      double lobe = std::pow(std::max(0.0, relight::math::dot(d, sun)), 8.0);
      double sky = 0.3 + 0.2 * std::max(0.0, d.y);
      m.at(i, j, 0) = static_cast<float>(sky + 4.0 * lobe);
      m.at(i, j, 1) = static_cast<float>(sky * 1.1 + 3.0 * lobe);
      m.at(i, j, 2) = static_cast<float>(sky * 1.4 + 2.0 * lobe);
    }
  return m;
}

/// One Lambertian pixel.
struct Surfel {
  Vec3 n;
  double albedo[3];
};

/// Random surfels facing the camera hemisphere (+z side), seeded.
inline std::vector<Surfel> random_surfels(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), a(0.2, 0.9);
  std::vector<Surfel> s;
  while (static_cast<int>(s.size()) < count) {
    Vec3 n{u(rng), u(rng), std::abs(u(rng))};
    if (relight::math::length(n) < 0.2) continue;
    s.push_back({relight::math::normalize(n), {a(rng), a(rng), a(rng)}});
  }
  return s;
}

/// The light-stage stack of `surfels` (a count x 1 image) under directional lights.
inline relight::artifacts::Stack lambert_stack(const std::vector<Surfel>& surfels,
                                               const relight::artifacts::LightSet& lights,
                                               relight::io::DType dtype = relight::io::DType::f32) {
  const int n = static_cast<int>(lights.directions.size());
  const int w = static_cast<int>(surfels.size());
  auto stack = relight::artifacts::Stack::in_memory(n, w, 1, dtype);
  for (int i = 0; i < n; ++i) {
    Image img(w, 1, 3);
    for (int p = 0; p < w; ++p) {
      double cosine = std::max(0.0, relight::math::dot(surfels[p].n, lights.directions[i]));
      for (int c = 0; c < 3; ++c)
        img.at(p, 0, c) = static_cast<float>(lights.intensities[i][c] * surfels[p].albedo[c] /
                                             relight::math::kPi * cosine);
    }
    stack.set_image(i, img);
  }
  return stack;
}

/// Exact radiance of each surfel under the (pixel) env map, rotated by angle_deg: the sum
/// over the map's pixels of rho / pi L dOmega max(0, n . w), computed directly.
inline std::vector<double> lambert_truth(const std::vector<Surfel>& surfels, const Image& env,
                                         double angle_deg = 0.0) {
  Image rot = relight::math::rotate_latlong_y(env, angle_deg * relight::math::kPi / 180.0);
  auto sr = relight::math::latlong_row_solid_angles(env.width, env.height);
  std::vector<double> out(surfels.size() * 3, 0.0);
  for (int j = 0; j < env.height; ++j)
    for (int i = 0; i < env.width; ++i) {
      Vec3 d = relight::math::latlong_pixel_direction(i, j, env.width, env.height);
      for (std::size_t p = 0; p < surfels.size(); ++p) {
        double cosine = std::max(0.0, relight::math::dot(surfels[p].n, d));
        for (int c = 0; c < 3; ++c)
          out[p * 3 + c] +=
              surfels[p].albedo[c] / relight::math::kPi * rot.at(i, j, c) * sr[j] * cosine;
      }
    }
  return out;
}

/// Relative RMSE of `got` (planar 3P) against interleaved `truth`.
inline double relative_rmse(const float* planar, const std::vector<double>& truth) {
  const std::size_t p = truth.size() / 3;
  double num = 0, den = 0;
  for (std::size_t q = 0; q < p; ++q)
    for (int c = 0; c < 3; ++c) {
      double e = planar[c * p + q] - truth[q * 3 + c];
      num += e * e;
      den += truth[q * 3 + c] * truth[q * 3 + c];
    }
  return std::sqrt(num / den);
}

/// All frames of relight_frames collected into one planar K x 3P buffer (checks the blocks
/// arrive in order and cover every frame).
inline std::vector<float> all_frames(const relight::artifacts::StackView& s,
                                     const relight::stages::FrameWeights& fw, std::size_t block) {
  std::vector<float> out(static_cast<std::size_t>(fw.frames) * s.row_elements(), -1.0f);
  int next = 0;
  relight::stages::relight_frames(s, fw, block, [&](int first, int count, const float* f) {
    CHECK(first == next);
    next = first + count;
    std::copy(f, f + static_cast<std::size_t>(count) * s.row_elements(),
              out.begin() + static_cast<std::ptrdiff_t>(first * s.row_elements()));
  });
  CHECK(next == fw.frames);
  return out;
}

}  // namespace ls_test
