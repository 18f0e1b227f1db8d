#include "math/response.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>


namespace relight::math {

double CameraResponse::linear(double z, int c) const {
  z = std::clamp(std::isfinite(z) ? z : 0.0, 0.0, 1.0);
  switch (curve) {
    case ResponseCurve::linear:
      return z;
    case ResponseCurve::gamma:
      return std::pow(z, gamma);
    case ResponseCurve::srgb:
      return z <= 0.04045 ? z / 12.92 : std::pow((z + 0.055) / 1.055, 2.4);
    case ResponseCurve::table: {
      const auto& g = log_table[static_cast<std::size_t>(std::clamp(c, 0, 2))];
      assert(g.size() == 256);
      const double x = z * 255.0;
      const auto i0 = static_cast<std::size_t>(std::min(254.0, std::floor(x)));
      const double f = x - static_cast<double>(i0);
      return std::exp((1.0 - f) * g[i0] + f * g[i0 + 1]);
    }
  }
  return z;
}

double hat_weight(double z, double low, double high) {
  if (!(z > low) || !(z < high)) return 0.0;
  const double mid = 0.5 * (low + high), half = 0.5 * (high - low);
  return 1.0 - std::abs(z - mid) / half;
}

}  // namespace relight::math
