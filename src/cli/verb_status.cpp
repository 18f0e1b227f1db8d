// `relight-pipeline status PIPELINE.yaml --capture CAPTURE.yaml`: the stale nodes and why
// (new, params changed, input changed, stage version changed, output missing).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/app.h"
#include "cli/runner.h"

namespace relight::cli {

void add_status_verb(CLI::App& app, int& exit_code) {
  struct Options {
    std::string pipeline, capture, cache;
    std::vector<std::string> force, overrides;
  };
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "status",
      "List the nodes a run would execute and why (new, params changed, input changed, stage "
      "version changed, output missing), or 'no work to do.'. Reads the cache, never writes.");
  verb->add_option("pipeline", o->pipeline, "Pipeline manifest (YAML)")->required();
  verb->add_option("--capture", o->capture, "Capture manifest (YAML)")->required();
  verb->add_option("--cache", o->cache,
                   "Cache folder (default: $RELIGHT_CACHE, else ./.relight-cache)");
  verb->add_option("--force", o->force, "As for run: count this stage kind or node id as stale")
      ->allow_extra_args(false);
  verb->add_option("--set", o->overrides, "Override a pipeline value: key.path=value")
      ->allow_extra_args(false);
  verb->callback([o, &exit_code] {
    LoadedPipeline loaded = load_and_plan(o->pipeline, o->capture, o->overrides);
    core::ExecutorOptions opt;
    opt.cache_dir = o->cache.empty() ? default_cache_dir() : std::filesystem::path(o->cache);
    opt.force = {o->force.begin(), o->force.end()};
    StageRunner runner;
    core::Executor executor(loaded.plan.graph, runner, opt);
    core::print_plan(executor.plan(), stdout);
    exit_code = 0;
  });
}

}  // namespace relight::cli
