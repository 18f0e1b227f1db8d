// Stage `relight_basis`: relights a capture under an env map with a fitted basis
// (math/basis_projection.h): every rotation of the map (weights.json's angles, the same as
// the Voronoi path's) is projected onto the J basis terms, then ONE tiled product per colour
// plane, (rotations x J) x (J x pixels), on the stack's BLAS path (relight_frames) gives every
// frame. Frames are clamped at 0 (a fitted function may dip below 0 between samples: no
// negative light reaches a frame; how many values were clamped goes in used.json).
// Normalisation as relight's: max_channel_sum divides by the Voronoi path's alpha (the
// largest per-channel sum of the env map's light over the lights' intensities).
//
// Inputs: "bases" (basis.json of one or more fits) with "coefficients" (their
// coefficients.rla, same order), optional "choice" (the `basis` stage's choice.json: the
// basis it names is used; without it the single basis), optional "voronoi" (the Voronoi
// path's relit/ frames, copied when the choice is voronoi), "pixels" (compacted stacks),
// "lights", "envmap" (working resolution), "angles" (weights.json). Outputs: relit/ (as
// relight's) and used.json {"name", "terms", "outside", "sampling_radius_deg",
// "clamped_values", "choice": the choice's summary}.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "artifacts/basis.h"
#include "artifacts/directions.h"
#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/basis_projection.h"
#include "math/lambertian.h"
#include "math/sphere.h"
#include "stages/basis_fit.h"
#include "stages/params.h"
#include "stages/relight.h"
#include "stages/shared_params.h"

namespace relight::stages {

using artifacts::Stack;
using artifacts::StackView;

namespace {
constexpr SlotDecl kInputs[] = {
    {"bases", Arity::many, ArtifactType::table},
    {"coefficients", Arity::many, ArtifactType::stack},
    {"choice", Arity::optional, ArtifactType::table},
    {"voronoi", Arity::optional, ArtifactType::frames},
    {"pixels", Arity::optional, ArtifactType::pixel_list},
    {"lights", Arity::one, ArtifactType::directions},
    {"envmap", Arity::one, ArtifactType::envmap},
    {"angles", Arity::one, ArtifactType::angles},
};
constexpr OutputDecl kOutputs[] = {
    {"relit", "relit/", ArtifactType::frames},
    {"used", "used.json", ArtifactType::table},
};
constexpr ParamDecl kParams[] = {
    kNormaliseParam,
    kExposureStopsParam,
    {.name = "outside",
     .type = ParamType::choice,
     .default_json = R"("nearest")",
     .choices = "nearest|fade",
     .doc = "Light from unsampled directions: nearest light or faded out."},
};

void run(const StageIO& io);
}  // namespace

RELIGHT_STAGE_KIND(relight_basis) = {"relight_basis", 1, kInputs, kOutputs, kParams, run};

namespace {

void copy_frames(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::create_directories(to);
  for (const auto& e : std::filesystem::directory_iterator(from))
    if (e.is_regular_file()) std::filesystem::copy_file(e.path(), to / e.path().filename());
}

void run(const StageIO& io) {
  ParamReader p(relight_stage_kind_relight_basis, io.params);
  const bool normalise = p.choice("normalise") != "none";
  const double exposure = std::exp2(p.number("exposure_stops"));
  const std::string outside = p.choice("outside");
  p.finish();
  const auto& bases = io.input_list("bases");
  const auto& coeffs = io.input_list("coefficients");
  if (bases.size() != coeffs.size())
    fail("relight_basis: {} basis descriptions for {} coefficient files", bases.size(),
         coeffs.size());
  nlohmann::json used;
  std::string chosen;
  if (!io.input_list("choice").empty()) {
    const nlohmann::json choice = artifacts::read_json_file(io.input("choice"));
    chosen = choice.value("chosen", "");
    used["choice"] = choice.value("summary", "");
  }
  used["name"] = chosen;
  used["outside"] = outside;
  const auto dir = io.output("relit");
  if (chosen == "voronoi") {
    if (io.input_list("voronoi").empty())
      fail("relight_basis: the choice is voronoi but no Voronoi frames were given");
    copy_frames(io.input("voronoi"), dir);
    write_file_atomic(io.output("used.json"), used.dump(1));
    return;
  }
  int pick = -1;
  for (std::size_t i = 0; i < bases.size(); ++i) {
    const nlohmann::json j = artifacts::read_json_file(bases[i]);
    if (chosen.empty() || j.value("name", "") == chosen) {
      if (j.contains("skipped"))
        fail("relight_basis: {} was not fitted: {}", j.value("name", "?"),
             j["skipped"].get<std::string>());
      pick = static_cast<int>(i);
      break;
    }
  }
  if (pick < 0) fail("relight_basis: no fitted basis is called '{}'", chosen);
  const math::LightBasis basis =
      artifacts::basis_from_json(artifacts::read_json_file(bases[pick]), bases[pick].string());
  const artifacts::LightSet lights = artifacts::read_light_set(io.input("lights"));
  const Image env = io::read_image(io.input("envmap"));
  if (env.channels != 3) fail("{}: expected an RGB env map", io.input("envmap").string());
  const nlohmann::json angles_json = artifacts::read_json_file(io.input("angles"));
  std::vector<double> angles_deg;
  if (angles_json.contains("angles_deg") && angles_json["angles_deg"].is_array())
    for (const auto& a : angles_json["angles_deg"])
      if (a.is_number()) angles_deg.push_back(a.get<double>());
  if (angles_deg.empty())
    fail("{}: expected {{\"angles_deg\": [degrees, ...]}}", io.input("angles").string());
  const Stack coef = Stack::map_file(coeffs[pick], io.input_list("pixels").empty()
                                                       ? std::nullopt
                                                       : std::optional(io.input("pixels")));
  const Stack planes = basis.model == math::BasisModel::lambertian
                           ? lambertian_relight_planes(coef.view())
                           : Stack();
  const StackView v = basis.model == math::BasisModel::lambertian ? planes.view() : coef.view();
  std::vector<double> angles;
  for (double a : angles_deg) angles.push_back(a * math::kPi / 180.0);
  const auto projected = math::project_envmap(
      env, angles, basis, lights.directions, lights.intensities,
      outside == "fade" ? math::OutsideLight::fade : math::OutsideLight::nearest);
  FrameWeights fw;
  fw.frames = static_cast<int>(angles.size());
  fw.lights = v.images;
  for (auto& pl : fw.plane) pl.assign(static_cast<std::size_t>(fw.frames) * v.images, 0.0f);
  for (int k = 0; k < fw.frames; ++k) {
    const auto& pk = projected[static_cast<std::size_t>(k)];
    const double scale = normalise && pk.alpha > 0 ? exposure / pk.alpha : exposure;
    fw.scale.push_back(scale);
    for (int j = 0; j < v.images; ++j)
      for (int c = 0; c < 3; ++c) {
        const float x = static_cast<float>(pk.weights[static_cast<std::size_t>(j) * 3 + c] * scale);
        if (!std::isfinite(x))
          fail(
              "relight_basis: the weight of frame {} term {} is not finite; check "
              "exposure_stops",
              k, j);
        fw.plane[c][static_cast<std::size_t>(k) * v.images + j] = x;
      }
  }
  std::filesystem::create_directories(dir);
  std::size_t clamped = 0;
  relight_frames(v, fw, default_block_bytes(v), [&](int first, int count, const float* frames) {
    for (int b = 0; b < count; ++b) {
      Image img = artifacts::image_from_planar(
          frames + static_cast<std::size_t>(b) * v.row_elements(), v.width, v.height);
      for (float& x : img.data)
        if (x < 0 || !std::isfinite(x)) {
          x = 0;
          ++clamped;
        }
      io::write_image(dir / artifacts::frame_file_name(first + b, ".exr"), img);
      io.report(static_cast<double>(first + b + 1) / fw.frames,
                fmt::format("frame {}/{}", first + b + 1, fw.frames));
    }
  });
  artifacts::write_frame_set_index(dir, angles_deg, fw.scale);
  used["name"] = basis.name();
  used["terms"] = v.images;
  used["sampling_radius_deg"] = math::sampling_radius(lights.directions) * 180.0 / math::kPi;
  used["clamped_values"] = clamped;
  write_file_atomic(io.output("used.json"), used.dump(1));
}

}  // namespace

}  // namespace relight::stages
