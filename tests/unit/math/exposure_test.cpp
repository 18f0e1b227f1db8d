// Exposure arithmetic (math/exposure.h, thesis 5.4.1): relative exposures, stops, the
// reference scaling factor and the manifest/EXIF reconciliation.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "base/error.h"
#include "math/exposure.h"

using namespace relight;
using namespace relight::math;

TEST_CASE("relative exposure is t (ISO/100) / N^2") {
  CHECK(relative_exposure(1.0 / 15, 8.0, 100) == doctest::Approx(1.0 / 15 / 64));
  CHECK(relative_exposure(1.0, 2.0, 400) == doctest::Approx(1.0));  // 4x ISO cancels 2 stops
  // One stop per doubled shutter, per halved ISO, per aperture step of sqrt(2).
  CHECK(stops_between(relative_exposure(2, 4, 100), relative_exposure(1, 4, 100)) ==
        doctest::Approx(1.0));
  CHECK(stops_between(relative_exposure(1, 4 * std::sqrt(2.0), 100),
                      relative_exposure(1, 4, 100)) == doctest::Approx(-1.0));
  CHECK_THROWS_WITH_AS(relative_exposure(0.0, 8, 100), doctest::Contains("shutter"), UserError);
  CHECK_THROWS_AS(relative_exposure(1.0, 8, -100), UserError);
}

TEST_CASE("Program mode: the thesis's bird shutters give its scaling factors (table 5.3)") {
  // Reference 1/8 s; the thesis lists the distances -2/3, -5/3, -4, -2, -10/3 stops.
  const double ref = relative_exposure(1.0 / 8, 5.6, 100);
  const std::vector<std::pair<double, double>> rows = {
      {1.0 / 5, -2.0 / 3}, {0.4, -5.0 / 3}, {2.0, -4.0}, {0.5, -2.0}, {1.3, -10.0 / 3}};
  for (const auto& [shutter, distance] : rows) {
    const double f = exposure_scale_factor(relative_exposure(shutter, 5.6, 100), ref);
    // Camera shutter values are nominal third stops, so 1.3 s is 3.38 stops, not 3.33.
    CHECK(std::log2(f) == doctest::Approx(distance).epsilon(0.03));
  }
  // A picture shot at 4x the exposure is brought back by a factor 1/4 (2 stops down).
  CHECK(exposure_scale_factor(4.0, 1.0) == doctest::Approx(0.25));
  CHECK_THROWS_AS(exposure_scale_factor(0.0, 1.0), UserError);
}

TEST_CASE("EXIF fills what the manifest omits, the manifest wins a disagreement, with a warning") {
  std::vector<std::string> warnings;
  const ExposureSettings manifest{1.0 / 15, std::nullopt, 200.0};
  const ExposureSettings exif{1.0 / 30, 8.0, 200.0};
  const auto r = reconcile_exposure(manifest, exif, "cap.yaml: condition 'a' bracket 0", warnings);
  CHECK(*r.shutter == doctest::Approx(1.0 / 15));
  CHECK(*r.aperture == 8.0);
  CHECK(*r.iso == 200.0);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("shutter") != std::string::npos);
  CHECK(warnings[0].find("using the manifest") != std::string::npos);
}
