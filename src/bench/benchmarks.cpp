// The table of benchmarks and the argument parsing they share.
#include <CLI/CLI.hpp>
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
    {"tradeoff",
     "quality presets draft/standard/final: time, peak memory and error vs truth (CSV, SVG)",
     tradeoff_bench},
    {"bases", "fitted lighting bases vs the Voronoi path: fit, weights, relight time and memory",
     bases_bench},
};

}  // namespace

std::span<const Benchmark> benchmarks() { return kBenchmarks; }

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
