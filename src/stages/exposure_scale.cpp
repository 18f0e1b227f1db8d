#include "stages/exposure_scale.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/params.h"

namespace relight::stages {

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
                      "using the manifest's value",
                      where, what, *m, *e));
    return m;
  };
  return {pick(manifest.shutter, exif.shutter, "shutter"),
          pick(manifest.aperture, exif.aperture, "aperture"), pick(manifest.iso, exif.iso, "ISO")};
}

void scale_image(Image& image, double factor) {
  const int colour = image.channels == 4 ? 3 : image.channels;
  const auto f = static_cast<float>(factor);
  for (std::size_t p = 0; p < image.pixel_count(); ++p)
    for (int c = 0; c < colour; ++c)
      image.data[p * static_cast<std::size_t>(image.channels) + static_cast<std::size_t>(c)] *= f;
}

void run_exposure_scale(const StageIO& io) {
  ParamReader p("exposure_scale", io.params);
  const double exposure = p.number("exposure", 0.0);
  const double reference = p.number("reference_exposure", 0.0);
  p.finish();
  const double factor = exposure_scale_factor(exposure, reference, "exposure_scale");
  const auto& targets = io.input_list("targets");
  for (std::size_t k = 0; k < targets.size(); ++k) {
    Image im = io::read_image(targets[k]);
    scale_image(im, factor);
    io::write_image(io.output(fmt::format("scaled_{}.exr", k)), im);
  }
  const nlohmann::json table = {{"factor", factor}, {"stops", stops_between(exposure, reference)}};
  write_file_atomic(io.output("exposure_scale.json"), table.dump(2) + "\n");
}

}  // namespace relight::stages
