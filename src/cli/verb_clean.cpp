// `relight-pipeline clean [--cache DIR]`: drops cache objects that no current node record
// refers to, superseded node records, and debris of interrupted runs.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/app.h"
#include "cli/cache_options.h"
#include "cli/runner.h"

namespace relight::cli {

void add_clean_verb(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CacheOptions>();
  CLI::App* verb = app.add_subcommand(
      "clean",
      "Free cache space: keep the latest result of every node id, drop older node records and "
      "every object nothing refers to, and debris of interrupted runs. Published outputs are "
      "never touched.");
  add_cache_options(*verb, *o);
  verb->callback([o, &exit_code] {
    const std::filesystem::path dir = o->dir();
    const core::CleanReport r = core::clean_cache(dir, o->lock_timeout);
    std::printf("%s: removed %d objects (%.1f MB) and %d node records\n", dir.c_str(),
                r.objects_removed, static_cast<double>(r.bytes_freed) / 1e6, r.records_removed);
    std::fflush(stdout);
    exit_code = 0;
  });
}

}  // namespace relight::cli
