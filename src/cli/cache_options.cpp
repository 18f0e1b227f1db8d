#include "cli/cache_options.h"

#include "cli/runner.h"

namespace relight::cli {

std::filesystem::path CacheOptions::dir() const {
  return cache.empty() ? default_cache_dir() : std::filesystem::path(cache);
}

void add_cache_options(CLI::App& verb, CacheOptions& o) {
  verb.add_option("--cache", o.cache,
                  "Cache folder (default: $RELIGHT_CACHE, else ./.relight-cache)");
  verb.add_option("--lock-timeout", o.lock_timeout,
                  "Seconds to wait for a run holding the cache (default 300)")
      ->check(CLI::NonNegativeNumber);
}

}  // namespace relight::cli
