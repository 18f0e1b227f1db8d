#pragma once
/// `relight-pipeline bench NAME [ARGS...]`: benchmarks that compare a fast path with its
/// baseline in the same run and print a table with the ratio (DESIGN "Performance model").
/// Each benchmark lives in its own file (bench_<name>.cpp) and is one row of the table in
/// verb_bench.cpp; it parses its own ARGS (so `bench NAME --help` lists its options).
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace relight::cli {

/// What a benchmark receives: its name and the arguments after it, in order.
struct BenchArgs {
  std::string name;               ///< e.g. "relight"
  std::vector<std::string> args;  ///< e.g. {"--lights", "64", "--precision", "f16"}
};

/// A benchmark's entry point: prints its table on stdout and returns the exit code
/// (0 ok, 1 user error such as a bad option; --help prints the options and returns 0).
using BenchFn = int (*)(const BenchArgs& args);

/// `bench relight`: light-stage relighting, one blocked matrix product vs the per-frame loop
/// over images (bench_relight.cpp).
int bench_relight(const BenchArgs& args);

/// `bench hdr`: HDR merging (bench_hdr.cpp, by the office-room pipeline).
int bench_hdr(const BenchArgs& args);

/// `bench office`: the office-room methods against ground truth on a synthetic capture, in
/// several env maps, through the planner and executor (bench_office.cpp).
int bench_office(const BenchArgs& args);

/// `bench tradeoff`: the quality presets (pipelines/presets/) run as child processes on
/// synthetic captures: time, peak memory and error against truth, CSV + SVG (bench_tradeoff.cpp).
int bench_tradeoff(const BenchArgs& args);

/// Parses `args.args` (in order) with `app`, which the benchmark has set up with its options.
/// Returns -1 when parsing succeeded and the benchmark should run, else the exit code to
/// return: 0 after --help (printed), 1 for a usage error (its message printed on stderr).
int parse_bench_args(CLI::App& app, const BenchArgs& args);

}  // namespace relight::cli
