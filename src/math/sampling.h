#pragma once
/// Importance sampling of lat-long environment maps by the inverse cumulative distribution
/// function (thesis section 5.5.2, eq. 5.4-5.5): a pixel is drawn with probability
/// proportional to its intensity (mean of its channels) times its solid angle, then a point is
/// drawn uniformly inside it. Sampling routines come in a triple: sample, probability, invert.
#include <array>
#include <cstdint>
#include <vector>

#include "math/image.h"
#include "math/latlong.h"
#include "math/vec.h"

namespace relight::math {

/// Piecewise-constant distribution over the pixels of a W x H lat-long map.
class LatLongDistribution {
 public:
  /// Builds the distribution of `map` (1, 3 or 4 channels; only the first three are averaged).
  /// Negative and non-finite values count as 0. A map with no positive pixel gives an empty
  /// distribution (empty() is true; sampling it is a programming error).
  explicit LatLongDistribution(const Image& map);

  /// True when the map holds no energy.
  bool empty() const { return total_ <= 0.0; }
  /// Sum of intensity x solid angle over the map (intensity-weighted steradians).
  double total() const { return total_; }
  int width() const { return width_; }
  int height() const { return height_; }

  /// Maps (u1, u2) in [0, 1)^2 to continuous lat-long coordinates: u2 chooses the row through
  /// the marginal CDF, u1 the column through that row's conditional CDF; the remainders place
  /// the point inside the pixel (so the map is invertible).
  LatLongCoord sample(double u1, double u2) const;
  /// Probability of drawing pixel (i, j) (sums to 1 over the map).
  double pixel_probability(int i, int j) const;
  /// The (u1, u2) that sample() maps to `c` (for a pixel of non-zero probability).
  std::array<double, 2> invert(LatLongCoord c) const;

 private:
  int width_ = 0, height_ = 0;
  double total_ = 0.0;
  std::vector<double> row_cdf_;  ///< H + 1 values, from 0 to 1
  std::vector<double> col_cdf_;  ///< H x (W + 1) values, each row from 0 to 1
};

/// `count` directions drawn from `map` by importance sampling with a deterministic generator
/// seeded by `seed` (the same seed gives the same directions). An empty map gives none.
std::vector<Vec3> importance_sample_directions(const Image& map, int count, std::uint64_t seed);

}  // namespace relight::math
