#include "cli/runner.h"

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <exception>

#include "base/error.h"
#include "cli/app.h"
#include "stages/stage.h"

namespace relight::cli {

void StageRunner::run(const core::Node& node, const core::NodeJob& job) {
  const stages::StageKind* kind = stages::find_stage_kind(node.kind);
  if (kind == nullptr) fail("unknown stage kind '{}'", node.kind);
  if (kind->version != node.version)
    fail("stage '{}' is version {} but the plan was made for version {}", node.kind, kind->version,
         node.version);
  stages::StageIO io;
  io.params = node.params;
  io.inputs = job.inputs;
  io.output_dir = job.output_dir;
  io.progress = job.progress;
  try {
    kind->run(io);
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    // The one boundary where library exceptions (OpenCV, OpenEXR, NLopt...) become messages.
    fail("{}: {}", node.kind, e.what());
  }
}

LoadedPipeline load_and_plan(const std::filesystem::path& pipeline,
                             const std::filesystem::path& capture,
                             const std::vector<std::string>& overrides) {
  manifest::PipelineManifest p = manifest::load_pipeline(pipeline, overrides);
  for (const auto& w : p.warnings) spdlog::warn("{}", w.str());
  manifest::CaptureManifest c = manifest::load_capture(capture);
  plan::Plan plan = plan::plan_pipeline(p, c);
  return {std::move(p), std::move(c), std::move(plan)};
}

std::filesystem::path default_cache_dir() {
  const char* env = std::getenv("RELIGHT_CACHE");
  if (env != nullptr && *env != '\0') return env;
  return ".relight-cache";
}

std::filesystem::path default_out_dir(const manifest::CaptureManifest& capture) {
  return std::filesystem::path("out") / capture.name.value;
}

void add_executor_verbs(CLI::App& app, int& exit_code) {
  if (!plan::have_pipeline_planners()) return;
  add_run_verb(app, exit_code);
  add_status_verb(app, exit_code);
  add_dag_verb(app, exit_code);
  add_clean_verb(app, exit_code);
}

}  // namespace relight::cli
