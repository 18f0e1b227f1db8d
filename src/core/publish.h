#pragma once
/// Publishing: placing cache objects outside the cache, as the user's files under --out
/// (copies, each replaced atomically, folders swapped in whole) or as a workflow engine's
/// materialised symlinks (--node --materialise). Internal to src/core.
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "core/cache.h"
#include "core/executor.h"
#include "core/graph.h"

namespace relight::core {

/// True for a directory output name ("frames/").
inline bool is_dir_output(const std::string& name) { return !name.empty() && name.back() == '/'; }

/// "frames/" -> "frames"; a file output name as it is.
inline std::string strip_slash(const std::string& name) {
  return is_dir_output(name) ? name.substr(0, name.size() - 1) : name;
}

/// Destinations written by publishing, per folder, to find debris of interrupted publishing.
using Published = std::map<std::filesystem::path, std::set<std::string>>;

/// Copies every publication of `graph` whose node ran or was cached in `summary` from the cache
/// to `out`, adding each destination to `published`.
void publish(const Graph& graph, Cache& cache, const RunSummary& summary,
             const std::filesystem::path& out, bool durable, Published& published);

/// An exclusive flock() on a folder (not on a file inside it, which would become an output),
/// held for the object's lifetime: runs publishing into the same --out take turns.
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Removes "NAME.tmp.*" files and folders that an interrupted run left beside published
/// outputs NAME.
void remove_publish_debris(const Published& published);

/// Places node `n`'s outputs (result `r`) under `dir` (ExecutorOptions::materialise_dir).
void materialise(Cache& cache, const Node& n, const NodeResult& r,
                 const std::filesystem::path& dir, bool durable);

/// Fails when dir/<id>/.params exists and differs from the node's declaration.
void check_declaration(const Node& n, const std::filesystem::path& dir);

}  // namespace relight::core
