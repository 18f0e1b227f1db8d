#include "cli/stage_truth.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "artifacts/frames.h"
#include "artifacts/truth_record.h"
#include "artifacts/weights.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/params.h"
#include "synth/scene.h"
#include "synth/truth.h"

namespace relight::cli {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Stage kinds of the cli library (constant; bump a version when its output changes).
constexpr std::array<stages::StageKind, 1> kCliStageKinds = {{{"truth", 1, &run_truth}}};

/// linear_scale of truth/light_stage.json, 1 without the file.
double read_linear_scale(const stages::StageIO& io) {
  if (io.input_list("light_stage").empty()) return 1.0;
  return artifacts::read_linear_scale(io.input("light_stage"));
}

}  // namespace

const stages::StageKind* find_pipeline_stage_kind(std::string_view name) {
  if (const stages::StageKind* k = stages::find_stage_kind(name)) return k;
  for (const auto& k : kCliStageKinds)
    if (k.name == name) return &k;
  return nullptr;
}

void run_truth(const stages::StageIO& io) {
  stages::ParamReader pr("truth", io.params);
  const bool normalise =
      pr.choice("normalise", "max_channel_sum", {"max_channel_sum", "none"}) == "max_channel_sum";
  const double exposure = std::exp2(pr.number_in("exposure_stops", 0.0, -64.0, 64.0));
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

}  // namespace relight::cli
