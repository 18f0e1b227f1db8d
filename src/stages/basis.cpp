// Stage `basis`: the model choice of stages.basis.kind = auto (basis_cv.h). Inputs "stack"
// (+ "pixels") and "lights"; output choice.json:
//   {"chosen": "hsh2", "method": "leave-one-light-out" | "8-fold", "sample_pixels": n,
//    "candidates": [{"name": "hsh2", "error": 0.118} | {"name": "ptm", "skipped": "why"}, ...],
//    "summary": "hsh2 chosen: LOLO 0.118 vs lambertian 0.121, ptm 0.139, voronoi 0.158"}
// The chosen model is the candidate with the lowest error (ties: the earlier in the list,
// voronoi first). Its params are the keys of stages.basis; kind, order and outside are read
// by the planner. Near lights (directions.json "near"): each sampled pixel is scored with its
// own light directions and gains (basis_cv.h), on at most kNearSamplePixels pixels.
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "artifacts/directions.h"
#include "base/error.h"
#include "base/files.h"
#include "math/near_light.h"
#include "math/sphere.h"
#include "stages/basis_cv.h"
#include "stages/basis_fit.h"
#include "stages/basis_params.h"
#include "stages/params.h"
#include "stages/shared_params.h"
#include "stages/stack.h"

namespace relight::stages {

namespace {
/// Near lights: the most pixels the cross-validation scores (each is fitted per fold).
constexpr std::size_t kNearSamplePixels = 512;

constexpr ParamDecl planner_param(ParamDecl decl) {
  decl.user = true;
  decl.planner = true;
  return decl;
}

constexpr SlotDecl kInputs[] = {
    {"stack", Arity::one, ArtifactType::stack},
    {"pixels", Arity::optional, ArtifactType::pixel_list},
    {"lights", Arity::one, ArtifactType::directions},
};
constexpr OutputDecl kOutputs[] = {
    {"choice", "choice.json", ArtifactType::table},
};
constexpr ParamDecl kParams[] = {
    {.name = "kind",
     .type = ParamType::choice,
     .default_json = R"("voronoi")",
     .choices = "auto|voronoi|lambertian|ptm|hsh|rbf",
     .user = true,
     .doc = "The lighting model relighting uses: voronoi (the thesis's cells of the sampled "
            "lights), a fitted basis, or auto (cross-validation picks the lowest error).",
     .planner = true},
    planner_param(kBasisOrderParam),
    user_param(kBasisLambdaParam),
    user_param(kBasisSigmaParam),
    user_param(kBasisDropDarkParam),
    user_param(kBasisDropBrightParam),
    {.name = "folds",
     .type = ParamType::integer,
     .default_json = "8",
     .lo = 2,
     .hi = 1000,
     .user = true,
     .doc = "auto: folds of the cross-validation for more than 64 lights (fewer: leave one "
            "light out)."},
    {.name = "sample_pixels",
     .type = ParamType::integer,
     .default_json = "4096",
     .lo = 16,
     .hi = 1 << 24,
     .user = true,
     .doc = "auto: pixels the cross-validation scores, evenly spaced over the stored pixels."},
    {.name = "outside",
     .type = ParamType::choice,
     .default_json = R"("nearest")",
     .choices = "nearest|fade",
     .user = true,
     .doc = "Env-map light from directions farther from every light than the capture's "
            "sampling radius: taken by the nearest light, or faded out (math/basis_projection.h).",
     .planner = true},
};

void run(const StageIO& io);
}  // namespace

RELIGHT_STAGE_KIND(basis) = {"basis", 2, kInputs, kOutputs, kParams, run};

namespace {

void run(const StageIO& io) {
  ParamReader p(relight_stage_kind_basis, io.params);
  CvOptions o;
  o.lambda = p.number("lambda");
  o.lambertian.lambda = o.lambda;
  o.lambertian.drop_dark = p.number("drop_dark");
  o.lambertian.drop_bright = p.number("drop_bright");
  o.rbf_sigma = p.number("rbf_sigma_deg") * math::kPi / 180.0;
  o.folds = p.integer("folds");
  const auto sample = static_cast<std::size_t>(p.integer("sample_pixels"));
  p.finish();
  const artifacts::Stack stack = map_stack_input(io);
  const artifacts::StackView v = stack.view();
  const artifacts::LightSet lights = artifacts::read_light_set(io.input("lights"));
  if (static_cast<int>(lights.directions.size()) != v.images)
    fail("{}: {} lights for a stack of {} images", io.input("lights").string(),
         lights.directions.size(), v.images);
  const int n = v.images;
  // Evenly spaced stored pixels (object pixels for a compacted stack). Near lights fit every
  // candidate anew per pixel and fold, so they score at most kNearSamplePixels.
  const std::size_t s = v.stored_pixels();
  const std::size_t count = std::min(lights.near ? std::min(sample, kNearSamplePixels) : sample, s);
  std::vector<float> samples(count * n * 3), one(static_cast<std::size_t>(n) * 3);
  PixelLights near;
  std::vector<math::Vec3> dirs;
  std::vector<double> gains;
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t stored = q * s / count;
    gather_samples(v, lights, stored, 1, one.data());
    std::copy(one.begin(), one.end(), samples.begin() + static_cast<std::ptrdiff_t>(q * n * 3));
    if (lights.near) {
      const std::size_t pix = v.compacted() ? v.pixel_index[stored] : stored;
      const auto w = static_cast<std::size_t>(v.width);
      math::near_samples_at_pixel(*lights.near, v.width, v.height, static_cast<int>(pix % w),
                                  static_cast<int>(pix / w), dirs, gains);
      near.directions.insert(near.directions.end(), dirs.begin(), dirs.end());
      near.gains.insert(near.gains.end(), gains.begin(), gains.end());
    }
  }
  nlohmann::json out;
  const int folds = fold_count(n, o);
  out["method"] = folds == n ? "leave-one-light-out" : fmt::format("{}-fold", folds);
  out["sample_pixels"] = count;
  out["lights"] = n;
  if (lights.near) out["near_lights"] = "per-pixel directions and inverse-square gains";
  out["candidates"] = nlohmann::json::array();
  std::vector<CvScore> scores;
  const auto candidates = all_candidates();
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    scores.push_back(
        cross_validate(candidates[c], lights, samples, o, lights.near ? &near : nullptr));
    const CvScore& sc = scores.back();
    out["candidates"].push_back(sc.ok ? nlohmann::json{{"name", sc.name}, {"error", sc.error}}
                                      : nlohmann::json{{"name", sc.name}, {"skipped", sc.skipped}});
    io.report(static_cast<double>(c + 1) / candidates.size(), sc.name);
  }
  const CvScore* best = nullptr;
  for (const auto& sc : scores)
    if (sc.ok && (best == nullptr || sc.error < best->error)) best = &sc;
  if (best == nullptr) fail("basis: no candidate could be scored on {} lights", n);
  out["chosen"] = best->name;
  std::vector<const CvScore*> rest;
  for (const auto& sc : scores)
    if (sc.ok && &sc != best) rest.push_back(&sc);
  std::sort(rest.begin(), rest.end(),
            [](const CvScore* a, const CvScore* b) { return a->error < b->error; });
  std::string others;
  for (const CvScore* sc : rest)
    others += fmt::format("{}{} {:.3f}", others.empty() ? "" : ", ", sc->name, sc->error);
  out["summary"] = fmt::format("{} chosen: {} {:.3f}{}{}", best->name,
                               folds == n ? "LOLO" : fmt::format("{}-fold CV", folds), best->error,
                               others.empty() ? "" : " vs ", others);
  write_file_atomic(io.output("choice.json"), out.dump(1));
}

}  // namespace

}  // namespace relight::stages
