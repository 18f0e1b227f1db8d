#include "stages/simulate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stages/params.h"
#include "stages/relight.h"
#include "stages/shared_params.h"
#include "stages/voronoi.h"

namespace relight::stages {
namespace {

/// `map` as 3-channel RGB (grey repeated, alpha dropped).
Image as_rgb(Image map) {
  if (map.channels == 3) return map;
  Image rgb(map.width, map.height, 3);
  for (std::size_t q = 0; q < map.pixel_count(); ++q)
    for (int c = 0; c < 3; ++c)
      rgb.data[q * 3 + c] = map.data[q * map.channels + std::min(c, map.channels - 1)];
  rgb.attributes = map.attributes;
  return rgb;
}

}  // namespace

std::string simulated_image_name(int k) { return fmt::format("sim_{:04d}.exr", k); }

Image simulate_under_probe(const StackView& stack, const LightSet& lights, const Image& probe,
                           const IntegrateOptions& options, const CellMap* cells) {
  if (static_cast<int>(lights.directions.size()) != stack.images)
    fail("simulate: {} light directions for a stack of {} images", lights.directions.size(),
         stack.images);
  if (probe.channels != 1 && probe.channels != 3 && probe.channels != 4)
    fail("simulate: a probe must have 1, 3 or 4 channels, found {}", probe.channels);
  const Image rgb = as_rgb(probe);
  std::optional<CellMap> own;
  if (cells == nullptr || cells->width != rgb.width || cells->height != rgb.height) {
    own = voronoi_cells(lights.directions, rgb.width, rgb.height);
    cells = &*own;
  }
  const Weights w = integrate_weights(rgb, lights, {0.0}, options, cells);
  RelightOptions ro;
  ro.normalise = Normalisation::none;
  const FrameWeights fw = frame_weights(w, ro);
  Image out;
  relight_frames(stack, fw, default_block_bytes(stack), [&](int, int, const float* frames) {
    out = image_from_planar(frames, stack.width, stack.height);
  });
  for (std::size_t q = 0; q < out.data.size(); ++q)
    if (!std::isfinite(out.data[q]))
      fail("simulate: the relit image has a non-finite value at pixel {} (a probe holds Inf?)",
           q / 3);
  return out;
}

void run_simulate(const StageIO& io) {
  ParamReader p("simulate", io.params);
  const IntegrateOptions o = read_integrate_options(p);
  const int width = p.integer_in("width", 0, 0, 1 << 15);
  const int height = p.integer_in("height", 0, 0, 1 << 14);
  const nlohmann::json& ids = p.raw("conditions");
  p.finish();
  if ((width == 0) != (height == 0))
    fail("simulate: give both 'width' and 'height' of the probes' resolution, or neither");

  const auto& probes = io.input_list("probes");
  if (probes.empty()) fail("simulate: no probes given (input 'probes' is empty)");
  if (!ids.is_null() && (!ids.is_array() || ids.size() != probes.size()))
    fail("simulate: 'conditions' must list one id per probe ({}), found {}", probes.size(),
         ids.dump());
  const Stack stack = map_stack_input(io);
  const StackView v = stack.view();
  const LightSet lights = read_light_set(io.input("lights"));
  if (static_cast<int>(lights.directions.size()) != v.images)
    fail("{}: {} lights for the stack {} of {} images", io.input("lights").string(),
         lights.directions.size(), io.input("stack").string(), v.images);

  nlohmann::json report = {
      {"lights", v.images},
      {"width", v.width},
      {"height", v.height},
      {"integration", o.kind == IntegrationKind::point            ? "point"
                      : o.kind == IntegrationKind::gaussian_pixel ? "gaussian_pixel"
                                                                  : "gaussian_angular"},
      {"conditions", nlohmann::json::array()}};
  std::optional<CellMap> cells;
  for (std::size_t k = 0; k < probes.size(); ++k) {
    Image probe = io::read_image(probes[k]);
    if (probe.width != 2 * probe.height)
      fail("{}: a lat-long probe must be twice as wide as high, found {}x{}", probes[k].string(),
           probe.width, probe.height);
    if (width > 0 && (probe.width != width || probe.height != height))
      probe = math::resample_latlong(probe, width, height);
    probe = as_rgb(std::move(probe));
    for (float x : probe.data)
      if (!std::isfinite(x))
        fail("{}: the probe holds a non-finite value (NaN or Inf)", probes[k].string());
    if (!cells || cells->width != probe.width || cells->height != probe.height)
      cells = voronoi_cells(lights.directions, probe.width, probe.height);
    const Image img = [&] {
      try {
        return simulate_under_probe(v, lights, probe, o, &*cells);
      } catch (const UserError& e) {
        fail("{}: {}", probes[k].string(), e.what());
      }
    }();
    io::write_image(io.output(simulated_image_name(static_cast<int>(k))), img);
    const std::vector<double> energy = math::latlong_energy(probe);
    double mean = 0.0;
    for (float x : img.data) mean += x;
    mean /= static_cast<double>(std::max<std::size_t>(img.data.size(), 1));
    const std::string id =
        ids.is_array() && ids[k].is_string() ? ids[k].get<std::string>() : fmt::format("c{}", k);
    report["conditions"].push_back({{"id", id},
                                    {"image", simulated_image_name(static_cast<int>(k))},
                                    {"probe", probes[k].filename().string()},
                                    {"probe_energy", energy},
                                    {"image_mean", mean}});
    io.report(static_cast<double>(k + 1) / static_cast<double>(probes.size()),
              fmt::format("condition {}/{}", k + 1, probes.size()));
  }
  write_file_atomic(io.output("simulate.json"), report.dump(1));
}

namespace {
constexpr SlotDecl kSimulateInputs[] = {
    {"stack", Arity::one, ArtifactType::stack},
    {"pixels", Arity::optional, ArtifactType::pixel_list},
    {"lights", Arity::one, ArtifactType::directions},
    {"probes", Arity::many, ArtifactType::envmap},
};
constexpr OutputDecl kSimulateOutputs[] = {
    {"images", "sim_{:04d}.exr", ArtifactType::image, false, true},
    {"report", "simulate.json", ArtifactType::table},
};
constexpr ParamDecl kSimulateParams[] = {
    kIntegrationKindParam,
    kIntegrationVarianceParam,
    kIntegrationSigmaParam,
    kIntegrationIntensitiesParam,
    {.name = "width",
     .type = ParamType::integer,
     .default_json = R"(0)",
     .lo = 0,
     .hi = 1 << 15,
     .doc = "Probe resolution width, 0 for the probes' own."},
    {.name = "height",
     .type = ParamType::integer,
     .default_json = R"(0)",
     .lo = 0,
     .hi = 1 << 14,
     .doc = "Probe resolution height, 0 for the probes' own."},
    {.name = "conditions",
     .type = ParamType::array,
     .doc = "Condition id of each probe (planner)."},
};
}  // namespace

RELIGHT_STAGE_KIND(simulate) = {"simulate",      1,           kSimulateInputs, kSimulateOutputs,
                                kSimulateParams, run_simulate};

}  // namespace relight::stages
