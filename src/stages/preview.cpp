#include "stages/preview.h"

#include <algorithm>
#include <cmath>

#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "math/resize.h"
#include "stages/params.h"

namespace relight::stages {

ImageStats image_stats(const Image& image) {
  ImageStats s;
  s.width = image.width;
  s.height = image.height;
  s.channels = image.channels;
  const auto ch = static_cast<std::size_t>(image.channels);
  s.min.assign(ch, image.data.empty() ? 0.0 : HUGE_VAL);
  s.max.assign(ch, image.data.empty() ? 0.0 : -HUGE_VAL);
  s.mean.assign(ch, 0.0);
  for (std::size_t i = 0; i < image.data.size(); ++i) {
    const double v = image.data[i];
    const std::size_t c = i % ch;
    s.min[c] = std::min(s.min[c], v);
    s.max[c] = std::max(s.max[c], v);
    s.mean[c] += v;
  }
  const double n = static_cast<double>(std::max<std::size_t>(image.pixel_count(), 1));
  for (double& m : s.mean) m /= n;
  if (image.width > 0 && image.width == 2 * image.height) s.energy = math::latlong_energy(image);
  return s;
}

nlohmann::json image_stats_json(const ImageStats& s) {
  nlohmann::json j = {
      {"width", s.width}, {"height", s.height}, {"channels", s.channels},      {"min", s.min},
      {"max", s.max},     {"mean", s.mean},     {"latlong", !s.energy.empty()}};
  if (!s.energy.empty()) j["energy"] = s.energy;
  return j;
}

std::pair<int, int> preview_size(int width, int height, int max_width) {
  if (width <= max_width) return {width, height};
  const int h = static_cast<int>(std::lround(static_cast<double>(height) * max_width / width));
  return {max_width, std::max(h, 1)};
}

namespace {
constexpr SlotDecl kPreviewInputs[] = {
    {"image", Arity::one, ArtifactType::image},
};
constexpr OutputDecl kPreviewOutputs[] = {
    {"preview", "preview.png", ArtifactType::preview},
    {"stats", "stats.json", ArtifactType::table},
};
constexpr ParamDecl kPreviewParams[] = {
    {.name = "stops",
     .type = ParamType::number,
     .default_json = "0",
     .lo = -30.0,
     .hi = 30.0,
     .user = true,
     .doc = "Exposure of the preview PNG, stops (the statistics are of the image as it is)."},
    {.name = "max_width",
     .type = ParamType::integer,
     .default_json = "512",
     .lo = 8,
     .hi = 16384,
     .user = true,
     .doc = "Largest width of the preview PNG, pixels; a wider image is area-resized."},
};
}  // namespace

RELIGHT_STAGE_KIND(preview) = {"preview",      1,          kPreviewInputs, kPreviewOutputs,
                               kPreviewParams, run_preview};

void run_preview(const StageIO& io) {
  ParamReader p(relight_stage_kind_preview, io.params);
  const double stops = p.number("stops");
  const int max_width = p.integer("max_width");
  p.finish();
  const Image image = io::read_image(io.input("image"));
  const auto [w, h] = preview_size(image.width, image.height, max_width);
  io::write_display_png(io.output("preview.png"), math::resize_area(image, w, h), stops);
  write_file_atomic(io.output("stats.json"), image_stats_json(image_stats(image)).dump(1));
}

}  // namespace relight::stages
