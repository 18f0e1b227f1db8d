#include "math/rbf.h"

#include <algorithm>
#include <cmath>

#include "math/sphere.h"

namespace relight::math {

void rbf_eval(const std::vector<Vec3>& centres, double sigma, Vec3 l, double* out) {
  const double inv = 1.0 / (sigma * sigma);
  for (std::size_t i = 0; i < centres.size(); ++i)
    out[i] = std::exp((dot(l, centres[i]) - 1.0) * inv);
}

double rbf_default_sigma(const std::vector<Vec3>& lights) {
  if (lights.size() < 2) return kPi / 4;
  double sum = 0;
  for (double a : nearest_neighbour_angles(lights)) sum += a;
  return std::max(sum / static_cast<double>(lights.size()), kPi / 180.0);
}

}  // namespace relight::math
