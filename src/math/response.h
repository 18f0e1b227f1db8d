#pragma once
/// Camera response curves for HDR assembly (thesis section 2.2.3): the map from a stored pixel
/// value z (a code normalised to [0, 1], as io returns 8/16-bit files) to the relative linear
/// exposure X that produced it.
/// Recovering a curve from brackets is math/response_solve.h.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace relight::math {

/// The shape of a response curve.
enum class ResponseCurve {
  linear,  ///< X = z (raw or linear TIFF data)
  gamma,   ///< X = z^gamma (a display gamma, e.g. 2.2 for the light-stage data)
  srgb,    ///< X = the IEC 61966-2-1 sRGB decoding of z
  table,   ///< X = exp(g(255 z)), g a measured log response per channel (256 entries)
};

/// A camera response; `linear()` is its inverse, from pixel value to exposure.
struct CameraResponse {
  ResponseCurve curve = ResponseCurve::srgb;
  double gamma = 2.2;  ///< exponent for ResponseCurve::gamma (> 0)
  /// For ResponseCurve::table: per channel, g(code) = ln X for the 256 codes 0..255.
  std::array<std::vector<double>, 3> log_table;

  /// Relative linear exposure for pixel value z in [0, 1] (values outside are clamped) of
  /// channel c (0..2). Tables are interpolated linearly in g between codes. Never negative;
  /// 0 only at z = 0 for the analytic curves.
  double linear(double z, int c) const;
};

/// The hat weight of eq. 2.1 on [0, 1]: 0 at and below `low`, 0 at and above `high`, rising
/// linearly to 1 at the midpoint of [low, high]. Requires 0 <= low < high <= 1.
double hat_weight(double z, double low, double high);

}  // namespace relight::math
