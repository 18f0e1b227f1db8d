#pragma once
/// Spherical k-means (thesis section 5.5.2): clusters unit directions by the largest dot
/// product (so the lat-long seam and the poles need no special case); each centre is the
/// normalised weighted mean of its members.
#include <cstdint>
#include <span>
#include <vector>

#include "math/vec.h"

namespace relight::math {

/// The clusters found.
struct SphereClusters {
  std::vector<Vec3> centres;    ///< unit vectors, one per cluster
  std::vector<double> weights;  ///< total weight of each cluster's members
  std::vector<int> assignment;  ///< cluster index of each input point
  int iterations = 0;           ///< Lloyd iterations run
};

/// Clusters `points` (unit vectors) with optional non-negative `weights` (empty: all 1) into
/// min(k, number of distinct points) clusters. Seeding is k-means++ (on 1 - cos distance) with
/// a generator seeded by `seed`; iterations stop when no assignment changes or after
/// `max_iterations`. A cluster that empties is re-seeded at the point farthest from its centre.
/// No points or k <= 0 give no clusters.
SphereClusters kmeans_sphere(std::span<const Vec3> points, std::span<const double> weights, int k,
                             std::uint64_t seed, int max_iterations = 100);

}  // namespace relight::math
