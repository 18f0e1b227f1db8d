#pragma once
/// The relighting block of the light-stage-like pipelines (light stage, free form), chosen by
/// stages.basis.kind:
///  - voronoi (the default): add_voronoi_relighting, unchanged;
///  - lambertian | ptm | hsh | rbf: fit/<model> (the fit stage of that model, on the stack and
///    directions) and per env map e: cells/<e>, weights/<e> (for the rotations' angles and the
///    truth), relight/<e> (relight_basis), the display nodes and the truth nodes;
///  - auto: basis/choice (the `basis` stage's cross-validation, published as
///    basis_choice.json), every candidate's fit (skipping those the lights cannot determine),
///    the Voronoi relight/<e>/voronoi, and relight/<e> relighting with the model the choice
///    names.
/// The decision "basis" in run.json says which, and where the run-time choice is recorded.
#include <filesystem>
#include <optional>
#include <string>

#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

/// Adds the relighting of `stack` with light set `directions` as stages.basis.kind says.
void add_relighting(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                    const manifest::CaptureManifest& capture, const std::string& pipeline_name,
                    const NodeHandle& directions, const NodeHandle& stack,
                    const std::optional<std::filesystem::path>& truth_scale);

}  // namespace relight::plan
