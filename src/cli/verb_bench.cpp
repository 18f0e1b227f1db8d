// `relight-pipeline bench NAME [ARGS...]`: runs one of the benchmarks of src/bench, handing it
// the way to plan and run a pipeline (load_and_plan and the StageRunner, runner.h).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/strings.h"
#include "bench/bench.h"
#include "cli/app.h"
#include "cli/runner.h"

namespace relight::cli {
namespace {

std::string benchmark_list() {
  std::string s;
  for (const auto& b : bench::benchmarks()) s += fmt::format("  {:<10} {}\n", b.name, b.summary);
  return s;
}

core::RunSummary plan_and_run(const std::filesystem::path& pipeline,
                              const std::filesystem::path& capture, core::ExecutorOptions opt) {
  LoadedPipeline loaded = load_and_plan(pipeline, capture, {});
  opt.run_info["decisions"] = loaded.plan.decisions;
  StageRunner runner;
  core::Executor executor(loaded.plan.graph, runner, opt);
  return executor.run();
}

}  // namespace

void add_bench_verb(CLI::App& app, int& exit_code) {
  auto name = std::make_shared<std::string>();
  CLI::App* verb = app.add_subcommand(
      "bench",
      "Run a benchmark that compares a fast path with its baseline in one run and "
      "prints a table with the ratio. `bench NAME --help` lists its options.\n"
      "Benchmarks:\n" +
          benchmark_list());
  // `bench NAME --help` must reach the benchmark, so the verb has no help flag of its own:
  // `bench --help` (or no NAME) prints the list instead.
  verb->set_help_flag();
  auto quiet = std::make_shared<bool>(false);
  verb->add_flag("-q,--quiet", *quiet, "No progress output (before NAME)");
  verb->add_option("NAME", *name, "Benchmark to run (--help: list them)");
  verb->prefix_command();  // everything after NAME belongs to the benchmark
  verb->callback([name, quiet, verb, &exit_code] {
    if (name->empty() || *name == "--help" || *name == "-h") {
      std::fputs(verb->help().c_str(), stdout);
      return;
    }
    bench::BenchArgs args;
    args.name = *name;
    args.args = verb->remaining();
    args.run_pipeline = plan_and_run;
    args.quiet = *quiet;
    std::vector<std::string> names;
    for (const auto& b : bench::benchmarks()) names.emplace_back(b.name);
    for (const auto& b : bench::benchmarks())
      if (args.name == b.name) {
        exit_code = b.run(args);
        return;
      }
    fail("bench: unknown benchmark '{}'{} (known: {})", args.name, did_you_mean(args.name, names),
         join(names, ", "));
  });
}

}  // namespace relight::cli
