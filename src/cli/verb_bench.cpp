// `relight-pipeline bench NAME [ARGS...]`: the table of benchmarks and the verb that runs one.
#include "cli/verb_bench.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/strings.h"
#include "cli/app.h"

namespace relight::cli {
namespace {

struct Benchmark {
  const char* name;
  const char* summary;
  BenchFn run;
};

// One row per benchmark (bench_<name>.cpp).
constexpr Benchmark kBenchmarks[] = {
    {"relight", "light-stage relighting: one BLAS product for all rotations vs the per-frame loop",
     bench_relight},
    {"hdr", "HDR merge: ours vs OpenCV MergeDebevec/CalibrateDebevec and pfstools", bench_hdr},
    {"office", "office room: every method against ground truth in several env maps (table + CSV)",
     bench_office},
    {"tradeoff",
     "quality presets draft/standard/final: time, peak memory and error vs truth (CSV, SVG)",
     bench_tradeoff},
};

std::string benchmark_list() {
  std::string s;
  for (const auto& b : kBenchmarks) s += fmt::format("  {:<10} {}\n", b.name, b.summary);
  return s;
}

}  // namespace

int parse_bench_args(CLI::App& app, const BenchArgs& args) {
  std::vector<std::string> reversed(args.args.rbegin(), args.args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 1;
  }
  return -1;
}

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
  verb->add_option("NAME", *name, "Benchmark to run (--help: list them)");
  verb->prefix_command();  // everything after NAME belongs to the benchmark
  verb->callback([name, verb, &exit_code] {
    if (name->empty() || *name == "--help" || *name == "-h") {
      std::fputs(verb->help().c_str(), stdout);
      return;
    }
    BenchArgs args;
    args.name = *name;
    args.args = verb->remaining();
    std::vector<std::string> names;
    for (const auto& b : kBenchmarks) names.emplace_back(b.name);
    for (const auto& b : kBenchmarks)
      if (args.name == b.name) {
        exit_code = b.run(args);
        return;
      }
    fail("bench: unknown benchmark '{}'{} (known: {})", args.name, did_you_mean(args.name, names),
         join(names, ", "));
  });
}

}  // namespace relight::cli
