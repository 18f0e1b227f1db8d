#pragma once
/// The synth renderer benchmark: brute-force (per-pixel) env integration against the fast
/// normal-grid path on one scene and env map, with the timing ratio and the error.
#include <string>

#include "synth/envmaps.h"

namespace relight::synth {

/// What to benchmark.
struct SynthBenchOptions {
  int size = 256;                 ///< image width and height (pixels)
  int env_width = 128;            ///< env map width (height = width / 2)
  EnvKind env = EnvKind::studio;  ///< procedural env map
  int grid_size = 128;            ///< grid nodes per side of the fast path
};

/// Timings (seconds, wall clock) and errors of the fast path relative to brute force.
struct SynthBenchResult {
  SynthBenchOptions options;
  int object_pixels = 0;
  int env_directions = 0;  ///< non-zero env pixels integrated
  double brute_seconds = 0;
  double fast_seconds = 0;
  double max_error = 0;     ///< max |fast - brute| over object pixels and channels / max brute
  double rms_error = 0;     ///< RMS of |fast - brute| / max brute
  double max_relative = 0;  ///< max |fast - brute| / brute where brute > 1% of the max
  /// A small table: the timings, their ratio and the errors.
  std::string table() const;
};

/// Runs the benchmark on the built-in egg scene (resized to options.size). Throws UserError
/// for sizes out of range (size 8..4096, env_width even 8..4096).
SynthBenchResult run_synth_bench(const SynthBenchOptions& options);

}  // namespace relight::synth
