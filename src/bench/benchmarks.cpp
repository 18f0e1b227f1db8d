// The table of benchmarks and the argument parsing they share.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/bench.h"

namespace relight::bench {
namespace {

// One row per benchmark (src/bench/<name>.cpp).
constexpr Benchmark kBenchmarks[] = {
    {"relight", "light-stage relighting: one BLAS product for all rotations vs the per-frame loop",
     relight_bench},
    {"hdr", "HDR merge: ours vs OpenCV MergeDebevec/CalibrateDebevec and pfstools", hdr_bench},
    {"office", "office room: every method against ground truth in several env maps (table + CSV)",
     office_bench},
    {"run",
     "whole runs at thesis size (cold and warm cache): time, CPU, memory, bytes, per node, vs "
     "the bare product",
     run_bench},
    {"tradeoff",
     "quality presets draft/standard/final: time, peak memory and error vs truth (CSV, SVG)",
     tradeoff_bench},
    {"accuracy", "every mode's methods against Blender Cycles renders, with the basis's limit",
     accuracy_bench},
    {"stack", "stack from 8-bit PNGs: the stack stage vs OpenCV's imread of the same files",
     stack_bench},
    {"bases", "fitted lighting bases vs the Voronoi path: fit, weights, relight time and memory",
     bases_bench},
};

}  // namespace

std::span<const Benchmark> benchmarks() { return kBenchmarks; }

std::unique_ptr<ProgressBar> progress_bar(const BenchArgs& args, const std::string& label) {
  return std::make_unique<ProgressBar>(stderr, label, isatty(fileno(stderr)) != 0, args.quiet);
}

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

}  // namespace relight::bench
