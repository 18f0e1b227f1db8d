#pragma once
/// The options of the verbs that work on a cache alone (clean, verify): --cache and
/// --lock-timeout, with the same defaults and help as `run`.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

namespace relight::cli {

struct CacheOptions {
  std::string cache;          ///< --cache; empty: $RELIGHT_CACHE, else ./.relight-cache
  double lock_timeout = 300;  ///< --lock-timeout, seconds to wait for a run holding the cache
  /// The cache folder these options name.
  std::filesystem::path dir() const;
};

/// Adds --cache and --lock-timeout to `verb`, stored in `o` (which must outlive the parse).
void add_cache_options(CLI::App& verb, CacheOptions& o);

}  // namespace relight::cli
