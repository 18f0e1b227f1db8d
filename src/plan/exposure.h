#pragma once
/// Exposure of a capture's pictures for the planners that merge them (office room, free form):
/// aperture and ISO from the manifest or the pictures' EXIF blocks (read before planning,
/// PlanInputs::exif), each bracket's relative exposure t (ISO/100) / N^2 (math/exposure.h), and
/// the manifest's shutters checked against EXIF. A bracket's missing shutter is filled from its
/// EXIF exposure time by the manifest loader.
#include <nlohmann/json.hpp>
#include <vector>

#include "manifest/capture.h"
#include "math/exposure.h"
#include "plan/inputs.h"

namespace relight::plan {

/// Aperture and ISO of condition `c`: the manifest's, else the first bracket's EXIF block's,
/// else f/1 and ISO 100 (the same for every condition, so they cancel in the ratios). A
/// manifest value that disagrees with EXIF by more than 1% wins, with a warning logged and
/// recorded in `decisions` under exposure.<id>.warnings; values read from EXIF are recorded
/// as decisions exposure.<id>.aperture / .iso.
math::ExposureSettings condition_settings(const manifest::Condition& c, const PlanInputs& inputs,
                                          nlohmann::json& decisions);

/// Relative exposure of every bracket of a list (its shutter, or the condition's shutter x
/// 2^stops, or the condition's shutter, or 1 for a single HDR picture) with the aperture and
/// ISO of `s`; with `decisions`, each manifest shutter is checked against its EXIF exposure
/// time first (more than 1% apart: a warning, logged and recorded; the manifest wins). Throws
/// UserError naming the bracket when a value is not positive.
std::vector<double> bracket_exposures(const std::vector<manifest::Bracket>& brackets,
                                      const manifest::Condition& c,
                                      const math::ExposureSettings& s, const PlanInputs& inputs,
                                      nlohmann::json* decisions = nullptr);

}  // namespace relight::plan
