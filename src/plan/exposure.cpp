#include "plan/exposure.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "base/error.h"

namespace relight::plan {

using manifest::Condition;
using nlohmann::json;

namespace {

/// Bracket `b`'s shutter from the manifest checked against its EXIF exposure time: more than
/// 1% apart is a warning (logged, and recorded in `decisions`) and the manifest wins.
void check_shutter_against_exif(const manifest::Bracket& b, const Condition& c,
                                const PlanInputs& inputs, json& decisions) {
  if (!b.shutter || b.shutter_from_exif) return;
  const math::ExposureSettings exif = exif_of(inputs, b.image.value);
  if (!exif.shutter) return;  // no readable EXIF block: nothing to compare
  const double m = b.shutter->value, e = *exif.shutter;
  if (std::abs(m - e) <= 0.01 * std::max(m, e)) return;
  const std::string w = fmt::format(
      "{}: the manifest's shutter {} s disagrees with {}'s EXIF exposure time {} s; using the "
      "manifest's",
      b.shutter->loc.str(), m, b.image.value.string(), e);
  spdlog::warn("{}", w);
  decisions["exposure." + c.id.value + ".warnings"].push_back(w);
}

}  // namespace

math::ExposureSettings condition_settings(const Condition& c, const PlanInputs& inputs,
                                          json& decisions) {
  math::ExposureSettings m;
  if (c.aperture) m.aperture = c.aperture->value;
  if (c.iso) m.iso = c.iso->value;
  math::ExposureSettings exif;
  // No readable EXIF block: the manifest (or the defaults) decide.
  if (!c.brackets.empty()) exif = exif_of(inputs, c.brackets[0].image.value);
  std::vector<std::string> warnings;
  math::ExposureSettings s = math::reconcile_exposure(m, exif, c.loc.str(), warnings);
  for (const auto& w : warnings) {
    spdlog::warn("{}", w);
    decisions["exposure." + c.id.value + ".warnings"].push_back(w);
  }
  if (!m.aperture && exif.aperture)
    decisions["exposure." + c.id.value + ".aperture"] = {{"value", *exif.aperture},
                                                         {"reason", "read from EXIF"}};
  if (!m.iso && exif.iso)
    decisions["exposure." + c.id.value + ".iso"] = {{"value", *exif.iso},
                                                    {"reason", "read from EXIF"}};
  // Neither the manifest nor EXIF: a default, said once per capture with the conditions it
  // applies to (relative exposures between conditions then assume one aperture and ISO).
  auto defaulted = [&](const char* what, double value, const std::string& shown) {
    json& d = decisions[std::string("exposure.default_") + what];
    if (d.is_null()) {
      const std::string picture =
          c.brackets.empty() ? std::string("its pictures") : c.brackets[0].image.value.string();
      const std::string w = fmt::format(
          "{}: condition '{}' gives no {} and {} has none in EXIF; using {} (the default) for "
          "it and every other such condition",
          c.loc.str(), c.id.value, what, picture, shown);
      spdlog::warn("{}", w);
      d = {{"value", value}, {"reason", "default: not in the manifest nor in EXIF"},
           {"warning", w}, {"conditions", json::array()}};
    }
    json& ids = d["conditions"];
    if (std::find(ids.begin(), ids.end(), c.id.value) == ids.end()) ids.push_back(c.id.value);
  };
  if (!s.aperture) {
    s.aperture = 1.0;
    defaulted("aperture", 1.0, "f/1");
  }
  if (!s.iso) {
    s.iso = 100.0;
    defaulted("ISO", 100.0, "ISO 100");
  }
  return s;
}

std::vector<double> bracket_exposures(const std::vector<manifest::Bracket>& brackets,
                                      const Condition& c, const math::ExposureSettings& s,
                                      const PlanInputs& inputs, json* decisions) {
  std::vector<double> out;
  for (const auto& b : brackets) {
    double t = 0.0;
    if (decisions != nullptr) check_shutter_against_exif(b, c, inputs, *decisions);
    if (b.shutter) {
      t = b.shutter->value;
    } else if (b.stops) {
      t = (c.shutter ? c.shutter->value : 1.0) * std::exp2(b.stops->value);
    } else if (c.shutter) {
      t = c.shutter->value;
    } else {
      t = 1.0;  // a single HDR picture: radiance as stored
    }
    out.push_back(math::relative_exposure(t, *s.aperture, *s.iso, b.loc.str()));
  }
  return out;
}

}  // namespace relight::plan
