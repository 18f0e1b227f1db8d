// verify_and_evict (verify.h): the whole-cache integrity check behind `relight-pipeline verify`.
#include "core/verify.h"

#include <fmt/format.h>

#include <cstdio>
#include <map>

#include "base/error.h"
#include "base/files.h"
#include "base/strings.h"
#include "core/cache.h"

namespace relight::core {

namespace fs = std::filesystem;

std::string VerifyReport::summary_line() const {
  return fmt::format("verify: {} objects checked ({:.1f} MB), {} damaged, {} evicted",
                     objects_checked, static_cast<double>(bytes) / 1e6, damaged, evicted);
}

namespace {

/// For each object name: who names it ("node 'ID' (KIND): cached output 'NAME'").
std::map<std::string, std::vector<std::string>> object_owners(Cache& cache) {
  std::map<std::string, std::vector<std::string>> owners;
  for (const std::string& key : cache.record_keys()) {
    const std::optional<NodeRecord> rec = cache.read_record(key);
    if (!rec) continue;
    for (const auto& [output, object] : rec->outputs)
      owners[object].push_back(
          fmt::format("node '{}' ({}): cached output '{}'", rec->id, rec->kind, output));
  }
  return owners;
}

}  // namespace

VerifyReport verify_and_evict(const fs::path& cache_dir, double lock_timeout_seconds) {
  VerifyReport report;
  Cache cache(cache_dir, nullptr);
  if (!cache.open_existing(lock_timeout_seconds, "checked")) return report;
  std::error_code ec;
  const auto owners = object_owners(cache);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(cache_dir / "objects", ec)) {
    const std::string name = e.path().filename().string();
    if (!is_temporary_name(name)) names.push_back(name);
  }
  for (const std::string& name : names) {
    ++report.objects_checked;
    if (cache.verify_object(name)) continue;
    ++report.damaged;
    cache.evict_object(name);
    ++report.evicted;
    auto it = owners.find(name);
    const std::string who = it == owners.end()
                                ? fmt::format("cache object {} (no node record names it)", name)
                                : join(it->second, "; ");
    report.warnings.push_back(
        fmt::format("{} is damaged (its bytes no longer match their hash); evicted, the next "
                    "run recomputes it",
                    who));
  }
  report.bytes = cache.bytes_verified();
  return report;
}

}  // namespace relight::core
