#pragma once
/// Exposure arithmetic (thesis 5.4.1). A picture's relative exposure is t (ISO/100) / N^2
/// (shutter t in seconds, aperture f-number N, ISO speed); one f-stop is a factor 2. Scaling a
/// picture by reference_exposure / exposure brings it to the reference condition's exposure,
/// so a capture shot in Program mode (a different shutter per condition) becomes
/// radiometrically consistent. The planners turn these into hdr_merge's exposures.
#include <optional>
#include <string>
#include <vector>

namespace relight::math {

/// Exposure settings of one picture; any of them may be unknown.
struct ExposureSettings {
  std::optional<double> shutter;   ///< seconds
  std::optional<double> aperture;  ///< f-number N
  std::optional<double> iso;       ///< ISO speed
};

/// t (ISO/100) / N^2. Throws UserError naming `where` when a value is not positive and finite.
double relative_exposure(double shutter_s, double aperture, double iso,
                         const std::string& where = "exposure");

/// The exposure at which a picture's values are the scene's radiance: 1 s at f/8, ISO 100, the
/// sensor model s = L t (ISO/100) (8/N)^2 of synth and of the Cycles scenes. Light probes are
/// merged to it (a probe given as one HDR image, and an env map, are taken to be in these
/// units), so a bracketed probe and an HDR one of the same light give the same weights.
double scene_radiance_exposure();

/// Exposure difference in f-stops, log2(exposure / reference): +1 is twice as bright.
double stops_between(double exposure, double reference);

/// Factor that brings a picture taken at `exposure` to `reference`: reference / exposure,
/// i.e. 2^-stops_between. Both must be > 0 and finite (throws UserError naming `where`).
double exposure_scale_factor(double exposure, double reference,
                             const std::string& where = "exposure");

/// Combines the manifest's settings with those read from a picture's EXIF block: a value the
/// manifest omits is taken from EXIF; when both are given and differ by more than 1% the
/// manifest wins and a warning naming `where` and both values is appended to `warnings`.
ExposureSettings reconcile_exposure(const ExposureSettings& manifest, const ExposureSettings& exif,
                                    const std::string& where, std::vector<std::string>& warnings);

}  // namespace relight::math
