#pragma once
/// Planner building blocks every pipeline kind shares (src/cli/plan_<kind>.cpp): the
/// pipeline-level params of a stage, env-map node names, the relight/frames params from the
/// pipeline's render and outputs sections, and the node blocks that come after relight
/// (background + frames, and ground-truth evaluation for synthetic captures). Planners only
/// build nodes: nothing here reads images or touches the cache.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "plan/plan.h"
#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"

namespace relight::plan {

/// The pipeline manifest's params for stage `kind` (an empty object when it has none).
nlohmann::json stage_params(const manifest::PipelineManifest& pipeline, const std::string& kind);

/// FILE:LINE:COL of stage `kind` in the pipeline manifest, else the manifest's path.
std::string where(const manifest::PipelineManifest& pipeline, const std::string& kind);

/// A node-id-safe name for env map `p` (its stem, other characters as '_'), made unique
/// against `used` with _2, _3... and added to it.
std::string env_name(const std::filesystem::path& p, std::set<std::string>& used);

/// The integrate stage's params for the Voronoi pipelines (light stage, free form): the
/// rotations (render.rotations, degrees) and stages.integrate's kind (the schema's `gaussian`
/// + `sigma` in degrees is the angular Gaussian; gaussian_pixel takes the thesis's pixel
/// variance), variance and intensities. Throws UserError naming the manifest line when sigma
/// is not a number of degrees (`auto` is for office rooms); `pipeline_name` goes in that message.
nlohmann::json integrate_params(const manifest::PipelineManifest& pipeline,
                                const std::string& pipeline_name);

/// The voronoi stage's params: render.working_resolution as width and height, when given.
nlohmann::json voronoi_params_of(const manifest::PipelineManifest& pipeline);

/// The relight (and truth) params from render: normalise and exposure_stops.
nlohmann::json relight_params(const manifest::PipelineManifest& pipeline);

/// The frames stage's params from outputs (exr, png, contact_sheet, video) and stages.frames
/// (fps).
nlohmann::json frames_params(const manifest::PipelineManifest& pipeline);

/// Whether the stack holds only the object's pixels (a compacted stack plus its pixel list):
/// when the capture has an object mask and the background is composited, which replaces every
/// pixel outside the mask. Records the decision "stack_object_pixels_only" in `plan` and returns
/// the pixel-list input the stack's readers take (empty for a full stack).
std::vector<core::InputRef> decide_compact_stack(Plan& plan,
                                                 const manifest::PipelineManifest& pipeline,
                                                 const manifest::CaptureManifest& capture);

/// After relight/<e>: background/<e> (when the capture has an object_mask and
/// background.enabled is not false) compositing the relit object over `envmap` (the working-
/// resolution env map, linear), then frames/<e>, published as frames/<e>. Records the
/// decision "background" in `plan` when it is left out. `loc` is the env map's manifest
/// location. The background (and evaluate, add_truth_nodes) get render.image_scale as param
/// image_scale: the object mask is reduced to the frames' scale as the stack's was.
void add_display_nodes(Plan& plan, const manifest::PipelineManifest& pipeline,
                       const manifest::CaptureManifest& capture, const std::string& e,
                       const std::string& loc, const core::InputRef& envmap);

/// For a capture with ground_truth: truth/<e> (cli stage `truth`: the analytic scene under
/// `envmap`, rotated by the angles of `weights_node`'s weights.json, in the relit frames'
/// units, with the radiance->image scale of `scale_file` when given) and evaluate/truth/<e>
/// (relight/<e>'s frames against it within the object mask), published as metrics.json
/// (metrics_<e>.json with several env maps). Does nothing without ground_truth.
void add_truth_nodes(Plan& plan, const manifest::PipelineManifest& pipeline,
                     const manifest::CaptureManifest& capture, const std::string& e,
                     const core::InputRef& envmap, const std::string& weights_node,
                     const std::optional<std::filesystem::path>& scale_file);

/// The Voronoi relighting of the light-stage-like pipelines (light stage, free form), per env map
/// e of render.envmaps: cells/<e> (voronoi of node "directions"'s directions.json),
/// weights/<e> (integrate, every rotation), relight/<e> (of node "stack"'s stack.rla, with
/// `pixels` as its pixel list when the stack is compacted), the display nodes, the published
/// cells/<e>.png and, for synthetic captures, the truth nodes with `scale_file`.
/// `pipeline_name` names the pipeline in error messages. Throws UserError when
/// render.envmaps is empty.
void add_voronoi_relighting(Plan& plan, const manifest::PipelineManifest& pipeline,
                            const manifest::CaptureManifest& capture,
                            const std::string& pipeline_name,
                            const std::vector<core::InputRef>& pixels,
                            const std::optional<std::filesystem::path>& scale_file);

}  // namespace relight::plan
