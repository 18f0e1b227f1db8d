// `relight-pipeline validate FILE...`: checks capture and pipeline manifests and reports every
// problem as FILE:LINE:COL: message (exit 0 when all are valid, 1 otherwise).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/app.h"
#include "manifest/pipeline.h"
#include "manifest/validate.h"
#include "plan/stage_use.h"

namespace relight::cli {

void add_validate_verb(CLI::App& app, int& exit_code) {
  struct Options {
    std::vector<std::string> files;
    std::vector<std::string> overrides;
  };
  auto options = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "validate",
      "Check capture and pipeline manifests (structure and meaning): every problem is printed "
      "on stderr as FILE:LINE:COL: message; valid files print 'FILE: ok'. Exit 0 when all are "
      "valid, 1 otherwise.");
  verb->add_option("files", options->files, "Manifest files (capture or pipeline YAML)")
      ->required();
  verb->add_option("--set", options->overrides,
                   "Override a pipeline value before checking: key.path=value (repeatable)");
  verb->callback([options, &exit_code] {
    bool all_ok = true;
    for (const auto& file : options->files) {
      manifest::Problems problems;
      const manifest::ManifestKind kind =
          manifest::validate_manifest(file, problems, options->overrides);
      // A valid pipeline: every stages.<kind> section and key must be one it uses.
      if (kind == manifest::ManifestKind::pipeline && problems.empty()) {
        manifest::Problems again;  // the same warnings a second time: not reported
        if (auto p = manifest::check_pipeline(file, again, options->overrides))
          plan::check_stage_use(*p, problems);
      }
      // Warnings (an LDR env map) once the file is valid: problems come first.
      if (problems.empty())
        for (const auto& w : problems.warnings)
          std::fprintf(stderr, "%s: warning: %s\n", w.loc.str().c_str(), w.message.c_str());
      if (problems.empty()) {
        std::printf("%s: ok\n", file.c_str());
      } else {
        all_ok = false;
        std::fprintf(stderr, "%s\n", problems.str().c_str());
      }
    }
    std::fflush(stdout);
    exit_code = all_ok ? 0 : 1;
  });
}

}  // namespace relight::cli
