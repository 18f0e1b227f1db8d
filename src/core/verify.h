#pragma once
/// `relight-pipeline verify`: rehashes every object of a cache, evicting the damaged ones (the
/// node that made one runs again next time, as when its output is missing).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace relight::core {

/// What verify_and_evict found.
struct VerifyReport {
  int objects_checked = 0;
  int damaged = 0;
  int evicted = 0;
  std::uint64_t bytes = 0;  ///< bytes read to check them
  /// One line per damaged object, naming the node(s) whose record names it and the output:
  /// "node 'hdr/c3' (hdr_merge): cached output 'radiance.exr' is damaged; evicted".
  std::vector<std::string> warnings;
  /// "verify: 42 objects checked (12.3 MB), 1 damaged, 1 evicted".
  std::string summary_line() const;
};

/// Checks that every object under cache_dir/objects hashes to its name and evicts those that
/// do not. Takes the cache lock (exclusive, waiting up to `lock_timeout_seconds`). A missing
/// cache folder is an empty cache; a folder that is not a relight cache is a UserError.
VerifyReport verify_and_evict(const std::filesystem::path& cache_dir,
                              double lock_timeout_seconds);

}  // namespace relight::core
