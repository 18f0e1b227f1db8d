#pragma once
/// What every planner reads from the pipeline manifest: the stages.<kind> sections (passed to
/// the stages unchanged, in the schema's names), their locations, env-map node names and the
/// params the render and outputs sections give relight and frames. Planners only build nodes:
/// nothing here reads files.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>

#include "manifest/pipeline.h"

namespace relight::plan {

/// The user's stages.<kind> params that reach the kind's nodes, unchanged: the section's keys
/// the kind declares as its params (not those read by the planner only, ParamDecl::planner;
/// the planner reads those itself with user_param). An empty object when the pipeline has no
/// such section.
nlohmann::json section(const manifest::PipelineManifest& pipeline, std::string_view kind);

/// A stages.<kind> key the planner reads itself (it shapes the graph): the pipeline's value,
/// else `fallback`, the schema's default.
nlohmann::json user_param(const manifest::PipelineManifest& pipeline, std::string_view kind,
                          std::string_view key, const nlohmann::json& fallback);

/// A stages.<kind> key the planner reads itself: the pipeline's value, else the default the
/// kind declares for it (internal error when the kind declares no default for `key`).
nlohmann::json user_param(const manifest::PipelineManifest& pipeline, std::string_view kind,
                          std::string_view key);

/// FILE:LINE:COL of stage `kind` in the pipeline manifest, else the manifest's path.
std::string where(const manifest::PipelineManifest& pipeline, std::string_view kind);

/// A node-id-safe name for env map `p` (its stem, other characters as '_'), made unique
/// against `used` with _2, _3... and added to it.
std::string env_name(const std::filesystem::path& p, std::set<std::string>& used);

/// render.rotations as a JSON array of degrees (rotations_deg of integrate and lighting_basis).
nlohmann::json rotations_deg(const manifest::PipelineManifest& pipeline);

/// render.working_resolution as {width, height} (voronoi, lighting_basis), {} when not given.
nlohmann::json working_resolution(const manifest::PipelineManifest& pipeline);

/// The params relight and truth share, from render: normalise and exposure_stops.
nlohmann::json render_params(const manifest::PipelineManifest& pipeline);

/// The relight stage's params: stages.relight and render_params.
nlohmann::json relight_params(const manifest::PipelineManifest& pipeline);

/// The frames stage's params from outputs (exr, png, contact_sheet, video) and stages.frames.
nlohmann::json frames_params(const manifest::PipelineManifest& pipeline);

}  // namespace relight::plan
