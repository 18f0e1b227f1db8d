#include "synth/truth_stage.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "artifacts/frames.h"
#include "artifacts/truth_record.h"
#include "artifacts/weights.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/params.h"
#include "stages/shared_params.h"
#include "synth/scene.h"
#include "synth/truth.h"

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
    {"weights", Arity::one, ArtifactType::weights},
    {"angles", Arity::one, ArtifactType::angles},
    {"light_stage", Arity::optional, ArtifactType::table},
};
constexpr stages::OutputDecl kTruthOutputs[] = {
    {"frames", "truth_{:04d}.exr", ArtifactType::image, false, true},
};
constexpr stages::ParamDecl kTruthParams[] = {
    stages::kNormaliseParam,
    stages::kExposureStopsParam,
};
}  // namespace

RELIGHT_STAGE_KIND(truth) = {"truth", 1, kTruthInputs, kTruthOutputs, kTruthParams, run_truth};

void run_truth(const stages::StageIO& io) {
  stages::ParamReader pr(relight_stage_kind_truth, io.params);
  const bool normalise = pr.choice("normalise") == "max_channel_sum";
  const double exposure = std::exp2(pr.number("exposure_stops"));
  pr.finish();
  const double linear_scale = read_linear_scale(io);
  const synth::Scene scene = synth::load_scene(io.input("scene"));
  const Image envmap = io::read_image(io.input("envmap"));
  const artifacts::Weights w = artifacts::read_weights(io.input("weights"), io.input("angles"));
  const synth::TruthRenderer renderer(scene);
  for (int k = 0; k < w.rotations; ++k) {
    double scale = linear_scale * exposure;
    if (normalise) {
      double sum[3] = {0, 0, 0};
      for (int i = 0; i < w.lights; ++i)
        for (int c = 0; c < 3; ++c) sum[c] += w.at(k, i, c);
      const double alpha = std::max({sum[0], sum[1], sum[2]});
      if (alpha > 0) scale /= alpha;
    }
    const double angle = w.angles_deg[static_cast<std::size_t>(k)];
    Image img = renderer.render(envmap, angle * kPi / 180.0, io.input("envmap").string());
    for (float& v : img.data) {
      v = static_cast<float>(v * scale);
      if (!std::isfinite(v))
        fail("truth: frame {} (rotation {} deg) of {} is not finite (scale {})", k, angle,
             io.input("scene").string(), scale);
    }
    io::write_image(io.output("truth_" + artifacts::frame_file_name(k, ".exr")), img);
    io.report(static_cast<double>(k + 1) / w.rotations,
              fmt::format("truth frame {}/{}", k + 1, w.rotations));
  }
}

}  // namespace relight::synth
