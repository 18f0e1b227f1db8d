// clean_cache and verify_cache (declared in executor.h): garbage collection and consistency
// checks of a cache folder.
#include <set>

#include "base/error.h"
#include "base/files.h"
#include "core/cache.h"
#include "core/executor.h"
#include "core/hash.h"

namespace relight::core {

namespace fs = std::filesystem;

namespace {

std::uint64_t size_of(const fs::path& p) {
  std::error_code ec;
  if (fs::is_regular_file(fs::symlink_status(p, ec))) return fs::file_size(p, ec);
  std::uint64_t total = 0;
  for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::end(it);
       it.increment(ec))
    if (it->is_regular_file(ec)) total += it->file_size(ec);
  return total;
}

}  // namespace

CleanReport clean_cache(const fs::path& cache_dir, double lock_timeout_seconds) {
  CleanReport report;
  Cache cache(cache_dir, nullptr);
  if (!cache.open_existing(lock_timeout_seconds, "removed")) return report;
  std::error_code ec;

  // The current result of each node id is the record its id record points to; older records
  // (superseded keys) and records whose objects are gone are dropped.
  std::set<std::string> live_keys;
  for (const auto& e : fs::directory_iterator(cache_dir / "ids", ec)) {
    try {
      const auto j = nlohmann::json::parse(read_file_text(e.path()));
      live_keys.insert(j.at("key").get<std::string>());
    } catch (const std::exception&) {
      fs::remove(e.path(), ec);
    }
  }
  std::set<std::string> referenced;
  for (const std::string& key : cache.record_keys()) {
    std::optional<NodeRecord> rec = cache.read_record(key);
    bool keep = rec.has_value() && live_keys.count(key) != 0;
    if (keep)
      for (const auto& [name, object] : rec->outputs)
        if (!cache.has_object(object)) keep = false;
    if (!keep) {
      fs::remove(cache_dir / "nodes" / (key + ".json"), ec);
      ++report.records_removed;
      continue;
    }
    for (const auto& [name, object] : rec->outputs) referenced.insert(object);
  }
  for (const auto& e : fs::directory_iterator(cache_dir / "objects", ec)) {
    const std::string name = e.path().filename().string();
    if (referenced.count(name) != 0) continue;
    report.bytes_freed += size_of(e.path());
    fs::remove_all(e.path(), ec);
    ++report.objects_removed;
  }
  return report;
}

std::vector<std::string> verify_cache(const fs::path& cache_dir) {
  std::vector<std::string> problems;
  Cache cache(cache_dir, nullptr);
  for (const std::string& key : cache.record_keys()) {
    const fs::path path = cache_dir / "nodes" / (key + ".json");
    std::optional<NodeRecord> rec = cache.read_record(key);
    if (!rec) {
      problems.push_back(path.string() + ": unreadable node record");
      continue;
    }
    for (const auto& [name, object] : rec->outputs) {
      const fs::path p = cache.object_path(object);
      std::error_code ec;
      if (!fs::exists(p, ec)) {
        problems.push_back(
            fmt::format("{}: output '{}' names missing object {}", path.string(), name, object));
        continue;
      }
      const bool dir = fs::is_directory(p, ec);
      const std::string expected =
          dir ? hash_tree(p) : hash_file(p) + fs::path(name).extension().string();
      if (expected != object)
        problems.push_back(fmt::format("{}: object {} holds bytes hashing to {}", path.string(),
                                       object, expected));
    }
  }
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(cache_dir / "ids", ec)) {
    if (is_temporary_name(e.path().filename().string())) continue;
    try {
      (void)nlohmann::json::parse(read_file_text(e.path())).at("key").get<std::string>();
    } catch (const std::exception&) {
      problems.push_back(e.path().string() + ": unreadable id record");
    }
  }
  return problems;
}

}  // namespace relight::core
