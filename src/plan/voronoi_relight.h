#pragma once
/// The Voronoi relighting of the light-stage-like pipelines (light stage, free form), per env
/// map e of render.envmaps: cells/<e> (voronoi of the directions), weights/<e> (integrate,
/// every rotation), relight/<e> (of the stack), the display nodes, the published
/// cells/<e>.png and, for synthetic captures, the truth nodes.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

/// stages.integrate as the integrate and simulate stages take it (the schema's `gaussian` +
/// `sigma` in degrees is the angular Gaussian; gaussian_pixel takes the thesis's pixel
/// variance). Throws UserError naming the manifest line when sigma is not a number of degrees;
/// `pipeline_name` goes in that message.
nlohmann::json integrate_params(const manifest::PipelineManifest& pipeline,
                                const std::string& pipeline_name);

/// The Voronoi nodes of one env map `e`: cells/<e>, weights/<e> and (with `relight`)
/// relight/<e>.
struct VoronoiEnvNodes {
  NodeHandle cells;
  NodeHandle weights;
  std::optional<NodeHandle> relit;
};

/// Adds cells/<e> (of the env map file `envmap`), weights/<e> (integrate with `integ`) and, when
/// `relight`, relight/<e> of `stack`, at manifest location `loc`.
VoronoiEnvNodes add_voronoi_env_nodes(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                                      const nlohmann::json& integ,
                                      const std::filesystem::path& envmap, const std::string& e,
                                      const std::string& loc, const NodeHandle& directions,
                                      const NodeHandle& stack, bool relight);

/// Adds the Voronoi relighting of `stack` (a compacted one with its pixel list) with the light
/// set `directions` (its output "directions"), for every env map. `truth_scale` is synth's
/// radiance -> image scale table (PlanInputs::truth_scale). Throws UserError when
/// render.envmaps is empty.
void add_voronoi_relighting(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                            const manifest::CaptureManifest& capture,
                            const std::string& pipeline_name, const NodeHandle& directions,
                            const NodeHandle& stack,
                            const std::optional<std::filesystem::path>& truth_scale);

}  // namespace relight::plan
