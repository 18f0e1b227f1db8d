// `relight-pipeline run PIPELINE.yaml --capture CAPTURE.yaml [...]`: plans the stage graph and
// runs every stale node against the cache, then publishes the outputs under --out.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "base/error.h"
#include "cli/app.h"
#include "cli/runner.h"
#include "report/page.h"

namespace relight::cli {

namespace {

struct Options {
  std::string pipeline, capture, out, cache, node, materialise;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool dry_run = false, no_report = false, quiet = false;
  std::vector<std::string> force, overrides;
  double lock_timeout = 300;
};

/// Plans and runs; `out_dir` is set to the output folder as soon as it is known.
void run_pipeline(const Options& o, int& exit_code, std::filesystem::path& out_dir) {
  LoadedPipeline loaded = load_and_plan(o.pipeline, o.capture, o.overrides);
  core::ExecutorOptions opt;
  opt.cache_dir = o.cache.empty() ? default_cache_dir() : std::filesystem::path(o.cache);
  opt.out_dir = o.out.empty() ? default_out_dir(loaded.capture) : std::filesystem::path(o.out);
  opt.jobs = o.jobs;
  opt.force = {o.force.begin(), o.force.end()};
  if (!o.node.empty()) opt.only_node = o.node;
  if (!o.materialise.empty()) {
    if (o.node.empty()) fail("--materialise needs --node ID");
    opt.materialise_dir = std::filesystem::absolute(o.materialise);
    if (o.out.empty()) opt.out_dir.clear();
  }
  out_dir = opt.out_dir;
  opt.lock_timeout_seconds = o.lock_timeout;
  opt.quiet = o.quiet;
  opt.run_info = {{"pipeline", o.pipeline},
                  {"capture", o.capture},
                  {"cache", opt.cache_dir.string()},
                  {"overrides", o.overrides},
                  {"decisions", loaded.plan.decisions}};
  // A decision taken at run time names the file that records it (basis: auto ->
  // basis_choice.json): run.json carries that file's content under its name.
  for (const auto& [name, d] : loaded.plan.decisions.items())
    if (d.is_object() && d.contains("record") && d["record"].is_string()) {
      const std::filesystem::path rec = d["record"].get<std::string>();
      opt.run_json_records[rec.stem().string()] = rec;
    }
  StageRunner runner;
  core::Executor executor(loaded.plan.graph, runner, opt);
  if (o.dry_run) {
    core::print_plan(executor.plan(), stdout);
    exit_code = 0;
    return;
  }
  const bool ok = executor.run().ok();
  if (!o.no_report) report::write_report_or_warn({opt.out_dir, opt.cache_dir, &loaded.plan.graph});
  exit_code = ok ? 0 : 1;
}

}  // namespace

void add_run_verb(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "run",
      "Run a pipeline on a capture: plan the stage graph, run the nodes whose inputs, params or "
      "stage version changed (the rest come from the cache), and publish the outputs. The last "
      "line is 'ran N of M nodes (K cached) in T s'.");
  verb->add_option("pipeline", o->pipeline, "Pipeline manifest (YAML)")->required();
  verb->add_option("--capture", o->capture, "Capture manifest (YAML)")->required();
  verb->add_option("--out", o->out, "Output folder (default: ./out/<capture name>)");
  verb->add_option("--cache", o->cache,
                   "Cache folder (default: $RELIGHT_CACHE, else ./.relight-cache)");
  verb->add_option("-j,--jobs", o->jobs, "Nodes run at once (default: the number of CPUs)")
      ->check(CLI::PositiveNumber);
  verb->add_flag("-n,--dry-run", o->dry_run, "Print what would run and why; run nothing");
  verb->add_flag("-q,--quiet", o->quiet,
                 "For scripts: no progress bars or lines and no per-node status lines (failures "
                 "and the last line stay)");
  verb->add_flag("--no-report", o->no_report,
                 "Do not write OUT/report.html (the self-contained page of what the run made)");
  verb->add_option("--force", o->force, "Rerun this stage kind or node id even if cached")
      ->allow_extra_args(false);
  verb->add_option("--set", o->overrides,
                   "Override a pipeline value: key.path=value (e.g. render.rotations=360)")
      ->allow_extra_args(false);
  verb->add_option("--node", o->node,
                   "Run only this node id; its inputs must already be in the cache");
  verb->add_option("--materialise", o->materialise,
                   "With --node (for workflow engines, see 'export'): also place the node's "
                   "outputs at DIR/<node id>/<output>; publishes nothing unless --out is given");
  verb->add_option("--lock-timeout", o->lock_timeout,
                   "Seconds to wait for another run holding the cache (default 300)")
      ->check(CLI::NonNegativeNumber);
  verb->callback([o, &exit_code] {
    // A run that stops before run.json is written (broken manifest, missing file, cache lock)
    // leaves an existing OUT/report.html as it is and says so; see report_early_failure.
    std::filesystem::path out_dir = o->out;
    try {
      run_pipeline(*o, exit_code, out_dir);
    } catch (const UserError& e) {
      if (o->no_report || o->dry_run || out_dir.empty()) throw;
      std::fprintf(stderr, "relight-pipeline: error: %s\n", e.what());
      report::report_early_failure(out_dir, o->pipeline, o->capture, e.what());
      exit_code = 1;
    }
  });
}

}  // namespace relight::cli
