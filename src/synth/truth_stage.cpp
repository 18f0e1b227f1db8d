#include "synth/truth_stage.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>
#include <cmath>

#include "artifacts/frames.h"
#include "artifacts/truth_record.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/light_directions.h"
#include "stages/params.h"
#include "stages/shared_params.h"
#include "synth/scene.h"
#include "synth/raster.h"
#include "synth/truth_rotations.h"

namespace relight::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// linear_scale of truth/light_stage.json, 1 without the file.
double read_linear_scale(const stages::StageIO& io) {
  if (io.input_list("light_stage").empty()) return 1.0;
  return artifacts::read_linear_scale(io.input("light_stage"));
}

}  // namespace

std::filesystem::path truth_scale_table(const std::filesystem::path& scene,
                                        std::string_view capture_kind) {
  return scene.parent_path() / (std::string(capture_kind) + ".json");
}

namespace {
using stages::Arity;
using stages::ArtifactType;
constexpr stages::SlotDecl kTruthInputs[] = {
    {"scene", Arity::one, ArtifactType::scene},
    {"envmap", Arity::one, ArtifactType::envmap},
    {"light_stage", Arity::optional, ArtifactType::table},
    {"intensities", Arity::optional, ArtifactType::capture_file},
};
constexpr stages::OutputDecl kTruthOutputs[] = {
    {"frames", "truth_{:04d}.exr", ArtifactType::image, false, true},
};
constexpr stages::ParamDecl kTruthParams[] = {
    stages::kNormaliseParam,
    stages::kExposureStopsParam,
    {.name = "rotations_deg",
     .type = stages::ParamType::array,
     .doc = "The frames' rotations about +y, degrees (render.rotations)."},
    {.name = "intensities",
     .type = stages::ParamType::choice,
     .default_json = R"("divide")",
     .choices = "divide|multiply|ignore",
     .doc = "How the light stage's intensities enter its frames (stages.integrate)."},
    {.name = "lights",
     .type = stages::ParamType::integer,
     .default_json = "0",
     .lo = 0,
     .hi = 1e8,
     .doc = "Lights of the capture (the intensities file's length; 0 without one)."},
};

/// The capture's light intensity per channel: the harmonic mean of its lights' (divide), their
/// mean (multiply), or 1 (ignore, or no intensities file).
std::array<double, 3> intensity_unit(const stages::StageIO& io, const std::string& use,
                                     int lights) {
  std::array<double, 3> unit{1.0, 1.0, 1.0};
  if (io.input_list("intensities").empty() || use == "ignore") return unit;
  const auto& path = io.input("intensities");
  const auto values = stages::parse_light_intensities(read_file_text(path), path.string(), lights);
  for (int c = 0; c < 3; ++c) {
    double sum = 0;
    for (const auto& v : values) sum += use == "divide" ? 1.0 / v[c] : v[c];
    unit[c] = use == "divide" ? values.size() / sum : sum / values.size();
  }
  return unit;
}

}  // namespace

RELIGHT_STAGE_KIND(truth) = {"truth", 2, kTruthInputs, kTruthOutputs, kTruthParams, run_truth};

void run_truth(const stages::StageIO& io) {
  stages::ParamReader pr(relight_stage_kind_truth, io.params);
  const bool normalise = pr.choice("normalise") == "max_channel_sum";
  const double exposure = std::exp2(pr.number("exposure_stops"));
  const std::string use = pr.choice("intensities");
  const int lights = pr.integer("lights");
  const auto& rot = pr.raw("rotations_deg");
  std::vector<double> angles_deg, angles;
  if (!rot.is_array() || rot.empty())
    fail("truth: 'rotations_deg' must be a non-empty list of degrees, found {}", rot.dump());
  for (const auto& a : rot) {
    if (!a.is_number() || !std::isfinite(a.get<double>()))
      fail("truth: 'rotations_deg' entries must be finite numbers, found {}", a.dump());
    angles_deg.push_back(a.get<double>());
    angles.push_back(a.get<double>() * kPi / 180.0);
  }
  pr.finish();
  const double linear_scale = read_linear_scale(io);
  const synth::Scene scene = synth::load_scene(io.input("scene"));
  // The env map as the user gave it, at its own resolution (never the pipeline's working map).
  const std::string env_name = io.input("envmap").string();
  const Image envmap = io::read_image(io.input("envmap"));
  if (envmap.channels != 3)
    fail("{}: expected a 3-channel (RGB) env map, found {} channel(s)", env_name, envmap.channels);
  // max_channel_sum: relight divides a frame by its weights' largest per-channel sum, i.e.
  // the map's energy in units of the lights' intensity. The truth divides by the same
  // quantity found without the pipeline: the original map's energy (rotation-invariant) over
  // the capture's intensity (the harmonic mean of its lights' for `divide`; 1 without them).
  double scale = linear_scale * exposure;
  double alpha = 0;
  if (normalise) {
    const std::vector<double> energy = math::latlong_energy(envmap);
    const std::array<double, 3> unit = intensity_unit(io, use, lights);
    for (int c = 0; c < 3; ++c) alpha = std::max(alpha, energy[c] / unit[c]);
    if (alpha > 0) scale /= alpha;
  }
  const synth::SurfaceBuffer surface = synth::cast_scene(scene);
  RotationTruthOptions options;
  options.progress = [&](double f) {
    io.report(0.95 * f, fmt::format("truth: {:.0f}% of the object pixels", 100 * f));
  };
  std::vector<Image> frames = render_rotations(surface, envmap, angles, env_name, options);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    Image& img = frames[k];
    for (float& v : img.data) {
      v = static_cast<float>(v * scale);
      if (!std::isfinite(v))
        fail("truth: frame {} (rotation {} deg) of {} is not finite (scale {})", k,
             angles_deg[k], io.input("scene").string(), scale);
    }
    img.attributes["relight:truth_scene"] = scene.name;
    img.attributes["relight:truth_rotation_deg"] = fmt::format("{}", angles_deg[k]);
    img.attributes["relight:truth_method"] = "rotation shifts (synth/truth_rotations.h)";
    img.attributes["relight:truth_env_size"] = fmt::format("{}x{}", envmap.width, envmap.height);
    io::write_image(
        io.output("truth_" + artifacts::frame_file_name(static_cast<int>(k), ".exr")), img);
    io.report(0.95 + 0.05 * static_cast<double>(k + 1) / static_cast<double>(frames.size()),
              fmt::format("truth frame {}/{}", k + 1, frames.size()));
  }
}

}  // namespace relight::synth
