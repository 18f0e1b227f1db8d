#include "math/exposure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "base/error.h"

namespace relight::math {

namespace {

void check_positive(double v, const std::string& where, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v))
    fail("{}: {} must be positive and finite, found {}", where, what, v);
}

}  // namespace

double relative_exposure(double shutter_s, double aperture, double iso, const std::string& where) {
  check_positive(shutter_s, where, "shutter time (s)");
  check_positive(aperture, where, "aperture (f-number)");
  check_positive(iso, where, "ISO");
  return shutter_s * (iso / 100.0) / (aperture * aperture);
}

double scene_radiance_exposure() { return relative_exposure(1.0, 8.0, 100.0); }

double stops_between(double exposure, double reference) { return std::log2(exposure / reference); }

double exposure_scale_factor(double exposure, double reference, const std::string& where) {
  check_positive(exposure, where, "exposure");
  check_positive(reference, where, "reference exposure");
  return reference / exposure;
}

ExposureSettings reconcile_exposure(const ExposureSettings& manifest, const ExposureSettings& exif,
                                    const std::string& where, std::vector<std::string>& warnings) {
  auto pick = [&](const std::optional<double>& m, const std::optional<double>& e,
                  const char* what) -> std::optional<double> {
    if (!m) return e;
    if (e && std::abs(*m - *e) > 0.01 * std::max(std::abs(*m), std::abs(*e)))
      warnings.push_back(
          fmt::format("{}: {} is {} in the manifest but {} in the EXIF data; "
                      "using the manifest's value, {}",
                      where, what, *m, *e, *m));
    return m;
  };
  return {pick(manifest.shutter, exif.shutter, "shutter"),
          pick(manifest.aperture, exif.aperture, "aperture"), pick(manifest.iso, exif.iso, "ISO")};
}

}  // namespace relight::math
