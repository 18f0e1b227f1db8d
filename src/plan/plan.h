#pragma once
/// The planner registry: turns a pipeline manifest and a capture manifest into the stage graph
/// the executor runs. One planner per pipeline kind, each in its own file
/// (src/plan/<kind>.cpp, e.g. light_stage.cpp), listed in the constant table of plan.cpp. A
/// planner only builds nodes: it does no I/O (what it needs from files is read before, into
/// PlanInputs, plan/inputs.h) and never touches the cache.
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/inputs.h"

namespace relight::plan {

/// What a planner returns.
struct Plan {
  core::Graph graph;
  /// `auto` choices the planner made (mask set, Gaussian width, sample counts...), each with
  /// its reason, e.g. {"find_lights.mask_set": {"value": "low_freq", "reason": "..."}}.
  /// Copied into run.json.
  nlohmann::json decisions = nlohmann::json::object();
};

/// A planner: builds the graph for one pipeline kind. Throws UserError (naming the manifest
/// file and line) when the two manifests do not fit together (e.g. an office-room pipeline
/// on a light-stage capture).
using PlanFn = Plan (*)(const manifest::PipelineManifest& pipeline,
                        const manifest::CaptureManifest& capture, const PlanInputs& inputs);

/// One row of the planner table.
struct PipelinePlanner {
  manifest::PipelineKind kind;
  PlanFn plan;
  /// The stage kinds whose stages.<kind> sections this pipeline reads (any other section is
  /// an error: stage_use.h).
  std::span<const std::string_view> uses;
};

/// Every pipeline kind that can be planned (the constant table in plan.cpp; may be empty).
std::span<const PipelinePlanner> pipeline_planners();

/// The planner of pipeline kind `kind`, or nullptr.
const PipelinePlanner* find_planner(manifest::PipelineKind kind);

/// True when at least one pipeline kind can be planned: the verbs run/status/dag/clean are
/// registered (and listed in --help) only then.
bool have_pipeline_planners();

/// Plans `pipeline` on `capture` with `inputs` by dispatching on pipeline.kind, then
/// validates the graph. Throws UserError listing every stages.<kind> section or key the
/// pipeline does not use (stage_use.h), UserError "FILE:LINE:COL: unknown pipeline kind 'x' (known:
/// ...)" when no planner handles the kind, and whatever the planner throws.
Plan plan_pipeline(const manifest::PipelineManifest& pipeline,
                   const manifest::CaptureManifest& capture, const PlanInputs& inputs);

/// read_plan_inputs, then plan_pipeline: what the verbs call.
Plan plan_pipeline(const manifest::PipelineManifest& pipeline,
                   const manifest::CaptureManifest& capture);

}  // namespace relight::plan
