#pragma once
/// Benchmarks that compare a fast path with its baseline in the same run and print a table
/// with the ratio (DESIGN "Performance model"), run by `relight-pipeline bench NAME [ARGS...]`
/// (cli/verb_bench.cpp). Each benchmark lives in its own file (src/bench/<name>.cpp), is one
/// row of benchmarks() (benchmarks.cpp) and parses its own ARGS (so `bench NAME --help` lists
/// its options).
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/progress_bar.h"
#include "core/executor.h"

namespace CLI {
class App;
}

namespace relight::bench {

/// Plans pipeline manifest `pipeline` for capture manifest `capture` and runs the graph with
/// `options`, the planner's decisions added to options.run_info as "decisions". Throws
/// UserError for a manifest or planning error. The layer that bridges the executor and the
/// stage kinds provides it (cli: load_and_plan and StageRunner), so benchmarks that run whole
/// pipelines (`bench office`) go through the real planner and executor.
using RunPipelineFn = std::function<core::RunSummary(const std::filesystem::path& pipeline,
                                                     const std::filesystem::path& capture,
                                                     core::ExecutorOptions options)>;

/// What a benchmark receives: its name, the arguments after it (in order) and how to run a
/// pipeline.
struct BenchArgs {
  std::string name;               ///< e.g. "relight"
  std::vector<std::string> args;  ///< e.g. {"--lights", "64", "--precision", "f16"}
  RunPipelineFn run_pipeline;     ///< set by the caller; benchmarks that plan need it
  /// `bench --quiet NAME`: no progress output (a benchmark reports its long phases through a
  /// ProgressBar made with progress_bar() below, never through global state).
  bool quiet = false;
};

/// The progress reporter of a benchmark run: on stderr, a bar when it is a terminal, plain
/// lines otherwise, nothing with --quiet.
std::unique_ptr<ProgressBar> progress_bar(const BenchArgs& args, const std::string& label);

/// A benchmark's entry point: prints its table on stdout and returns the exit code
/// (0 ok, 1 user error such as a bad option; --help prints the options and returns 0).
using BenchFn = int (*)(const BenchArgs& args);

/// One benchmark: its name (`bench NAME`), a one-line summary and its entry point.
struct Benchmark {
  const char* name;
  const char* summary;
  BenchFn run;
};

/// Every benchmark, in the order `bench --help` lists them.
std::span<const Benchmark> benchmarks();

/// `bench relight`: light-stage relighting, one blocked matrix product vs the per-frame loop
/// over images (relight.cpp).
int relight_bench(const BenchArgs& args);

/// `bench hdr`: HDR merging (hdr.cpp, by the office-room pipeline).
int hdr_bench(const BenchArgs& args);

/// `bench office`: the office-room methods against ground truth on a synthetic capture, in
/// several env maps, through the planner and executor (office.cpp; needs args.run_pipeline).
int office_bench(const BenchArgs& args);

/// `bench tradeoff`: the quality presets (pipelines/presets/) run as child processes on
/// synthetic captures: time, peak memory and error against truth, CSV + SVG (tradeoff.cpp).
int tradeoff_bench(const BenchArgs& args);

/// `bench run`: whole `run`s (cold then warm cache) of a thesis-size light-stage capture, an
/// office-room capture and a synthetic capture with truth, beside the bare relight product
/// (run.cpp).
int run_bench(const BenchArgs& args);

/// What a child process cost (wait4): wall time from spawn to exit, CPU time (user + system,
/// of the child and the children it waited for, e.g. ffmpeg), peak resident memory.
struct ChildResult {
  int status = 0;  ///< exit code, or 128 + signal
  double wall_s = 0;
  double cpu_s = 0;
  double peak_mb = 0;
};

/// Runs `args` (args[0] is the executable) with stdout and stderr into `log`.
ChildResult run_child(const std::vector<std::string>& args, const std::filesystem::path& log);

/// This executable's path (/proc/self/exe), for benchmarks that rerun it as a child.
std::string self_exe();
/// `bench stack`: the stack stage on 8-bit PNGs vs OpenCV's imread of the same files and vs the
/// former one-image-at-a-time path (stack.cpp).
int stack_bench(const BenchArgs& args);
/// `bench bases`: per fitted lighting model, fit, weights and relight time and memory against
/// the Voronoi path on the same synthetic stack (bases.cpp).
int bases_bench(const BenchArgs& args);

/// Parses `args.args` (in order) with `app`, which the benchmark has set up with its options.
/// Returns -1 when parsing succeeded and the benchmark should run, else the exit code to
/// return: 0 after --help (printed), 1 for a usage error (its message printed on stderr).
int parse_bench_args(CLI::App& app, const BenchArgs& args);

/// `bench accuracy`: every mode's methods against scenes rendered by Blender Cycles, with the
/// basis's own limit (accuracy.cpp; needs args.run_pipeline and Blender).
int accuracy_bench(const BenchArgs& args);

}  // namespace relight::bench
