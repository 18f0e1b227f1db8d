#pragma once
/// The bridge between the executor (src/core) and the stage registry (src/stages), and what the
/// executor verbs (run, status, dag, clean) share: loading both manifests, planning, defaults.
#include <filesystem>
#include <string>
#include <vector>

#include "plan/plan.h"
#include "core/executor.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"

namespace CLI {
class App;
}

namespace relight::cli {

/// Runs a node by looking up its stage kind (stages::find_stage_kind) and calling it with a
/// StageIO built from the node's params and the job's inputs and output folder. A stage's
/// UserError passes through (cache paths replaced, see without_cache_paths); any other exception
/// (from OpenCV, OpenEXR, NLopt...) becomes a UserError "KIND: MESSAGE" so the FAILED block names
/// the stage. Throws UserError when the kind is unknown or its version differs from the node's (the
/// plan is stale).
class StageRunner : public core::NodeRunner {
 public:
  void run(const core::Node& node, const core::NodeJob& job) override;
};

/// `message` (a stage's error) with every cache path in it replaced by what the user knows: an
/// input that is another node's output becomes "'directions.json' (output of node 'lights')",
/// the node's own output folder "node 'frames/sky' output frames/0000.exr"; when anything was
/// replaced, the node and its manifest location are appended. The one place where a stage's
/// message crosses to the user (StageRunner::run), so no message names the cache.
std::string without_cache_paths(const core::Node& node, const core::NodeJob& job,
                                std::string message);

/// Both manifests and the graph planned from them.
struct LoadedPipeline {
  manifest::PipelineManifest pipeline;
  manifest::CaptureManifest capture;
  plan::Plan plan;
};

/// Loads the pipeline (with `overrides`, each "key.path=value") and the capture, and plans the
/// graph. Throws UserError listing every manifest problem, or the planner's error.
LoadedPipeline load_and_plan(const std::filesystem::path& pipeline,
                             const std::filesystem::path& capture,
                             const std::vector<std::string>& overrides);

/// The cache folder when --cache is not given: $RELIGHT_CACHE when set and non-empty, else
/// ./.relight-cache.
std::filesystem::path default_cache_dir();

/// The output folder when --out is not given: ./out/<capture name>.
std::filesystem::path default_out_dir(const manifest::CaptureManifest& capture);

/// `run PIPELINE --capture CAPTURE [...]` (verb_run.cpp).
void add_run_verb(CLI::App& app, int& exit_code);
/// `status PIPELINE --capture CAPTURE [...]`: stale nodes and why (verb_status.cpp).
void add_status_verb(CLI::App& app, int& exit_code);
/// `dag PIPELINE --capture CAPTURE [--format dot|text]` (verb_dag.cpp).
void add_dag_verb(CLI::App& app, int& exit_code);
/// `clean [--cache DIR]`: drops unreferenced cache objects (verb_clean.cpp).
void add_clean_verb(CLI::App& app, int& exit_code);

}  // namespace relight::cli
