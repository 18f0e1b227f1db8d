#include "math/kmeans_sphere.h"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <random>

namespace relight::math {

SphereClusters kmeans_sphere(std::span<const Vec3> points, std::span<const double> weights, int k,
                             std::uint64_t seed, int max_iterations) {
  SphereClusters out;
  const std::size_t n = points.size();
  if (n == 0 || k <= 0) return out;
  auto weight = [&](std::size_t i) { return weights.empty() ? 1.0 : std::max(weights[i], 0.0); };
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  // k-means++ seeding on the distance 1 - cos.
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  auto add_centre = [&](std::size_t i) {
    out.centres.push_back(points[i]);
    for (std::size_t p = 0; p < n; ++p)
      dist[p] = std::min(dist[p], std::max(0.0, 1.0 - dot(points[p], points[i])));
  };
  add_centre(std::min(n - 1, static_cast<std::size_t>(uni(rng) * static_cast<double>(n))));
  while (out.centres.size() < static_cast<std::size_t>(k)) {
    double total = 0.0;
    for (std::size_t p = 0; p < n; ++p) total += dist[p] * weight(p);
    if (!(total > 1e-15)) break;  // every remaining point coincides with a centre
    double target = uni(rng) * total;
    std::size_t pick = n - 1;
    for (std::size_t p = 0; p < n; ++p) {
      target -= dist[p] * weight(p);
      if (target <= 0.0 && dist[p] > 0.0) {
        pick = p;
        break;
      }
    }
    add_centre(pick);
  }
  const std::size_t kk = out.centres.size();
  out.assignment.assign(n, -1);
  out.weights.assign(kk, 0.0);
  for (int iter = 0; iter < std::max(1, max_iterations); ++iter) {
    out.iterations = iter + 1;
    bool changed = false;
    for (std::size_t p = 0; p < n; ++p) {
      int best = 0;
      double best_dot = -2.0;
      for (std::size_t c = 0; c < kk; ++c) {
        const double d = dot(points[p], out.centres[c]);
        if (d > best_dot) {
          best_dot = d;
          best = static_cast<int>(c);
        }
      }
      if (out.assignment[p] != best) changed = true;
      out.assignment[p] = best;
    }
    std::vector<Vec3> sums(kk);
    std::fill(out.weights.begin(), out.weights.end(), 0.0);
    for (std::size_t p = 0; p < n; ++p) {
      const auto c = static_cast<std::size_t>(out.assignment[p]);
      sums[c] = sums[c] + weight(p) * points[p];
      out.weights[c] += weight(p);
    }
    for (std::size_t c = 0; c < kk; ++c) {
      if (length(sums[c]) > 1e-12) {
        out.centres[c] = normalize(sums[c]);
        continue;
      }
      // Empty (or antipodally balanced) cluster: move it to the worst-served point.
      std::size_t far = 0;
      double worst = -1.0;
      for (std::size_t p = 0; p < n; ++p) {
        const double d =
            1.0 - dot(points[p], out.centres[static_cast<std::size_t>(out.assignment[p])]);
        if (d > worst) {
          worst = d;
          far = p;
        }
      }
      out.centres[c] = points[far];
      changed = true;
    }
    if (!changed) break;
  }
  return out;
}

}  // namespace relight::math
