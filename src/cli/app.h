#pragma once
/// The `relight-pipeline` command line: verbs, exit codes (0 ok, 1 user error, 2 internal).
namespace CLI {
class App;
}

namespace relight::cli {

/// Runs the command line and returns the process exit code.
int main(int argc, char** argv);

/// Each verb lives in its own file (verb_<name>.cpp) and registers itself on the app here.
/// The callback it installs returns the verb's exit code through `exit_code`.
// (declarations follow, one per verb)
void add_probe_verb(CLI::App& app, int& exit_code);  ///< `probe`: light probe -> lat-long map
void add_validate_verb(CLI::App& app, int& exit_code);  ///< `validate`: check manifests
void add_init_verb(CLI::App& app, int& exit_code);  ///< `init`: a manifest from a folder
void add_edit_verb(CLI::App& app, int& exit_code);  ///< `edit`: the mask and light editor page
void add_synth_verb(CLI::App& app, int& exit_code);  ///< `synth`: synthetic captures, truth
void add_bench_verb(CLI::App& app, int& exit_code);  ///< `bench`: benchmarks with ratios
/// `run`, `status`, `dag`, `clean` (runner.cpp), registered once a pipeline kind can be planned
void add_executor_verbs(CLI::App& app, int& exit_code);
/// `export`: the stage graph as a Snakefile (verb_export.cpp), registered once a planner exists
void add_export_verb(CLI::App& app, int& exit_code);

}  // namespace relight::cli
