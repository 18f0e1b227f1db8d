// `relight-pipeline clean [--cache DIR]`: drops cache objects that no current node record
// refers to, superseded node records, and debris of interrupted runs.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/app.h"
#include "cli/runner.h"

namespace relight::cli {

void add_clean_verb(CLI::App& app, int& exit_code) {
  struct Options {
    std::string cache;
    double lock_timeout = 300;
  };
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "clean",
      "Free cache space: keep the latest result of every node id, drop older node records and "
      "every object nothing refers to, and debris of interrupted runs. Published outputs are "
      "never touched.");
  verb->add_option("--cache", o->cache,
                   "Cache folder (default: $RELIGHT_CACHE, else ./.relight-cache)");
  verb->add_option("--lock-timeout", o->lock_timeout,
                   "Seconds to wait for a run holding the cache (default 300)")
      ->check(CLI::NonNegativeNumber);
  verb->callback([o, &exit_code] {
    const std::filesystem::path dir =
        o->cache.empty() ? default_cache_dir() : std::filesystem::path(o->cache);
    const core::CleanReport r = core::clean_cache(dir, o->lock_timeout);
    std::printf("%s: removed %d objects (%.1f MB) and %d node records\n", dir.c_str(),
                r.objects_removed, static_cast<double>(r.bytes_freed) / 1e6, r.records_removed);
    std::fflush(stdout);
    exit_code = 0;
  });
}

}  // namespace relight::cli
