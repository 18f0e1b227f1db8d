#pragma once
/// The ground-truth block of synthetic captures: truth/<e> (synth's `truth` stage, the analytic
/// scene under the user's env map file at its own resolution, at render.rotations, in the relit
/// frames' units, sharing no node with the pipeline it checks) and
/// evaluate/truth/<e> (the relit frames against it within the object mask), published as
/// metrics.json (metrics_<e>.json with several env maps).
#include <filesystem>
#include <optional>
#include <string>

#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

/// Adds truth/<e> and evaluate/truth/<e> for env map `e` when the capture has ground_truth
/// (nothing otherwise): the truth renders under `envmap` (the env map file of render.envmaps,
/// not the pipeline's resampled working map) at render.rotations, with the radiance -> image
/// scale table `truth_scale` when given and, for a light stage, the capture's intensities file
/// (the unit of max_channel_sum), and is compared with `relit`. Returns the truth node, or
/// nullopt.
std::optional<NodeHandle> add_truth_nodes(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                                          const manifest::CaptureManifest& capture,
                                          const std::string& e, const std::filesystem::path& envmap,
                                          const core::InputRef& relit,
                                          const std::optional<std::filesystem::path>& truth_scale,
                                          const std::optional<core::InputRef>& choice = std::nullopt);

/// evaluate/<id> in mode truth: `frames` against `truth` within the capture's object mask, at
/// render.image_scale, published to `to`.
NodeHandle add_truth_evaluation(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                                const manifest::CaptureManifest& capture, const std::string& id,
                                const core::InputRef& frames, std::vector<core::InputRef> truth,
                                const std::string& loc, const std::filesystem::path& to);

/// The publication name of an env map's metrics: `stem`.json with one env map, else
/// `stem`_<e>.json.
std::string metrics_name(const manifest::PipelineManifest& pipeline, const std::string& stem,
                         const std::string& e);

}  // namespace relight::plan
