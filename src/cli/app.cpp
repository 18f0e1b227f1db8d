#include "cli/app.h"

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "base/error.h"
#include "cli/verb_verify.h"
#include "math/blas.h"

namespace relight::cli {

int main(int argc, char** argv) {
  CLI::App app{
      "relight-pipeline: relight a photographed object under any HDR environment map.\n"
      "Turns a capture (exposure brackets, light probes, masks) described in a YAML manifest "
      "into relit frames, through a cached stage graph.",
      "relight-pipeline"};
  app.set_version_flag("--version", std::string("relight-pipeline ") + RELIGHT_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Debug logging on stderr");
  app.parse_complete_callback(
      [&] {
        spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info);
        spdlog::debug("BLAS: {}", math::blas_description());
      });

  int exit_code = 0;
  // Verbs, in the order --help lists them.
  add_executor_verbs(app, exit_code);  // run, status, dag, clean (once a planner exists)
  add_export_verb(app, exit_code);     // export (once a planner exists)
  add_verify_verb(app, exit_code);
  add_probe_verb(app, exit_code);
  add_init_verb(app, exit_code);
  add_edit_verb(app, exit_code);
  add_validate_verb(app, exit_code);
  add_synth_verb(app, exit_code);
  add_bench_verb(app, exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    // Usage errors are the user's: exit 1, as the command-line contract says.
    return rc == 0 ? 0 : 1;
  } catch (const UserError& e) {
    std::fprintf(stderr, "relight-pipeline: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relight-pipeline: internal error: %s\n", e.what());
    return 2;
  }
  return exit_code;
}

}  // namespace relight::cli
