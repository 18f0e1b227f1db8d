// Publishing (publish.h): cache objects placed as the user's outputs or as materialised links.
#include "core/publish.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <string_view>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "core/hash.h"

namespace relight::core {

namespace fs = std::filesystem;

namespace {

/// Snakemake's flag file in directory outputs (written after a job; not an output of ours).
constexpr std::string_view kSnakemakeFlag = ".snakemake_timestamp";

/// Gives a published copy (made from a read-only object) the usual rw-r--r-- permissions.
void make_user_file(const fs::path& path) {
  std::error_code ec;
  fs::permissions(path,
                  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                      fs::perms::others_read,
                  ec);
}

/// Copies `from` (object file `name`, checked intact) to `to` atomically unless `to` already
/// holds the same bytes (its digest is the object's name, so only `to` is hashed).
void publish_file(Cache& cache, const fs::path& from, const std::string& name, const fs::path& to,
                  bool durable) {
  std::error_code ec;
  if (fs::is_regular_file(to, ec) && fs::file_size(to, ec) == fs::file_size(from, ec) &&
      name.rfind(hash_file(to), 0) == 0)
    return;
  fs::create_directories(to.parent_path(), ec);
  if (ec) fail("{}: cannot create output folder: {}", to.parent_path().string(), ec.message());
  const fs::path tmp = temporary_path_beside(to);
  fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
  if (ec) fail("{}: cannot write output: {}", to.string(), ec.message());
  make_user_file(tmp);
  if (durable) sync_path(tmp);
  cache.fault("publish.before_rename");
  fs::rename(tmp, to, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    fail("{}: cannot move output into place: {}", to.string(), ec.message());
  }
  cache.fault("publish.after_rename");
}

/// True when `a` and `b` are regular files with the same bytes (the same file counts).
bool same_bytes(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(a, ec)) ||
      !fs::is_regular_file(fs::symlink_status(b, ec)))
    return false;
  if (fs::file_size(a, ec) != fs::file_size(b, ec)) return false;
  if (fs::equivalent(a, b, ec)) return true;
  return hash_file(a) == hash_file(b);
}

/// Files (and symlinks) under folder `dir`, as relative paths; empty when `dir` is not a folder.
std::set<fs::path> files_under(const fs::path& dir) {
  std::set<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir, ec))) return files;
  for (auto e = fs::recursive_directory_iterator(dir, ec); !ec && e != fs::end(e); e.increment(ec))
    if (!fs::is_directory(e->symlink_status(ec))) files.insert(e->path().lexically_relative(dir));
  return files;
}

/// How outputs are placed outside the cache: published copies (the user's files), or
/// materialised symlinks to the cache objects (for workflow engines: each link has its own
/// mtime, which Snakemake sets after a job, where hard links would share one with the object
/// and every other link to it).
enum class Placement { copy, symlink };

/// Creates `to` (which must not exist) from object file `from`.
void place(const fs::path& from, const fs::path& to, Placement how) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  if (ec) fail("{}: cannot create folder: {}", to.parent_path().string(), ec.message());
  if (how == Placement::symlink) {
    fs::create_symlink(from.lexically_relative(to.parent_path()), to, ec);
    if (ec) fail("{}: cannot create a link: {}", to.string(), ec.message());
    return;
  }
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) fail("{}: cannot write: {}", to.string(), ec.message());
  make_user_file(to);
}

/// True when `to` already is what place(from, to, how) would make.
bool is_placed(const fs::path& from, const fs::path& to, Placement how) {
  if (how == Placement::copy) return same_bytes(from, to);
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(to, ec))) return false;
  return fs::read_symlink(to, ec) == from.lexically_relative(to.parent_path()) && !ec;
}

/// Puts the folder `staged` (beside `dest`) in place of `dest`, which may be missing, and
/// removes the old content: one atomic exchange where the file system supports it
/// (renameat2 RENAME_EXCHANGE), else the old folder is renamed aside first. An interruption
/// leaves `dest` old or new (or, without exchange, briefly absent) and temporary folders
/// beside it, which the next run removes.
void swap_in_folder(Cache& cache, const fs::path& staged, const fs::path& dest) {
  std::error_code ec;
  cache.fault("publish.before_rename");
  if (fs::exists(fs::symlink_status(dest, ec))) {
    if (::renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, dest.c_str(), RENAME_EXCHANGE) != 0) {
      const fs::path old = temporary_path_beside(dest);
      fs::rename(dest, old, ec);
      if (ec) fail("{}: cannot replace the folder: {}", dest.string(), ec.message());
      fs::rename(staged, dest, ec);
      if (ec) {
        std::error_code ec2;
        fs::rename(old, dest, ec2);
        fail("{}: cannot replace the folder: {}", dest.string(), ec.message());
      }
      cache.fault("publish.after_rename");
      fs::remove_all(old, ec);
      return;
    }
    cache.fault("publish.after_rename");
    fs::remove_all(staged, ec);  // now the old content
    return;
  }
  fs::create_directories(dest.parent_path(), ec);
  fs::rename(staged, dest, ec);
  if (ec) fail("{}: cannot move the folder into place: {}", dest.string(), ec.message());
  cache.fault("publish.after_rename");
}

/// Makes folder `dest` hold exactly the files of folder `object` (placed `how`), plus the
/// files of `dest` that `keep` accepts (outputs of other publications inside it, or Snakemake's
/// flag file). Nothing is written when `dest` already does. Otherwise a complete new folder is
/// built beside it (unchanged copies as hard links to the old ones, so they keep their mtime)
/// and swapped in.
template <typename Keep>
void replace_folder(Cache& cache, const fs::path& object, const fs::path& dest, Placement how,
                    bool durable, const Keep& keep) {
  const std::set<fs::path> want = files_under(object);
  const std::set<fs::path> have = files_under(dest);
  std::set<fs::path> unchanged;
  bool same = true;
  for (const auto& rel : want) {
    if (have.count(rel) != 0 && is_placed(object / rel, dest / rel, how))
      unchanged.insert(rel);
    else
      same = false;
  }
  for (const auto& rel : have)
    if (want.count(rel) == 0 && !keep(rel)) same = false;
  std::error_code ec;
  if (same && fs::is_directory(fs::symlink_status(dest, ec))) return;
  const fs::path staged = temporary_path_beside(dest);
  fs::create_directories(staged, ec);
  if (ec) fail("{}: cannot create folder: {}", staged.string(), ec.message());
  auto keep_old = [&](const fs::path& rel) {
    fs::create_directories((staged / rel).parent_path(), ec);
    fs::create_hard_link(dest / rel, staged / rel, ec);
    if (ec) fs::copy(dest / rel, staged / rel, fs::copy_options::copy_symlinks, ec);
    if (ec) fail("{}: cannot keep the file: {}", (dest / rel).string(), ec.message());
  };
  for (const auto& rel : want) {
    if (unchanged.count(rel) != 0 && how == Placement::copy)
      keep_old(rel);
    else
      place(object / rel, staged / rel, how);
  }
  for (const auto& rel : have)
    if (want.count(rel) == 0 && keep(rel)) keep_old(rel);
  if (durable) {
    for (const auto& rel : want) sync_path(staged / rel);
    sync_path(staged);
  }
  swap_in_folder(cache, staged, dest);
}

/// True when `path` is `prefix` or lies inside it (both relative, lexically).
bool is_within(const fs::path& path, const fs::path& prefix) {
  auto p = path.begin();
  for (auto q = prefix.begin(); q != prefix.end(); ++q, ++p)
    if (p == path.end() || *p != *q) return false;
  return true;
}

}  // namespace

namespace {

/// The object that publication `p` places (empty when its node neither ran nor was cached).
std::string published_object(const Publication& p, const RunSummary& summary) {
  const NodeResult* r = nullptr;
  for (const auto& n : summary.nodes)
    if (n.id == p.from.node) r = &n;
  if (r == nullptr || (r->state != NodeState::ran && r->state != NodeState::cached)) return {};
  auto it = r->outputs.find(p.from.output);
  return it == r->outputs.end() ? std::string() : it->second;
}

}  // namespace

void publish(const Graph& graph, Cache& cache, const RunSummary& summary, const fs::path& out,
             bool durable, Published& published) {
  const auto& pubs = graph.publications();
  // Every object is checked (a memoised rehash: those made or checked earlier in this run are
  // not read again) before any is placed, so a damaged object never reaches `out`.
  for (const Publication& p : pubs) {
    const std::string name = published_object(p, summary);
    if (name.empty() || cache.verify_object(name)) continue;
    cache.evict_object(name);
    const Node* n = graph.find(p.from.node);
    fail(
        "node '{}' ({}): its output '{}' was damaged in the cache during this run; evicted it "
        "and published nothing; run again to recompute it",
        p.from.node, n != nullptr ? n->kind : "?", p.from.output);
  }
  for (std::size_t k = 0; k < pubs.size(); ++k) {
    const Publication& p = pubs[k];
    const fs::path dest = out / p.to;
    published[dest.parent_path()].insert(dest.filename().string());
    const std::string name = published_object(p, summary);
    if (name.empty()) continue;
    const fs::path object = cache.object_path(name);
    if (!is_dir_output(p.from.output)) {
      publish_file(cache, object, name, dest, durable);
      continue;
    }
    // A folder is replaced as a whole (no frames left over from a longer rotation), keeping
    // what other publications put inside it.
    std::vector<fs::path> inside;
    for (std::size_t q = 0; q < pubs.size(); ++q) {
      const fs::path rel =
          pubs[q].to.lexically_normal().lexically_relative(p.to.lexically_normal());
      if (q != k && !rel.empty() && *rel.begin() != "..") inside.push_back(rel);
    }
    replace_folder(cache, object, dest, Placement::copy, durable, [&](const fs::path& rel) {
      for (const auto& prefix : inside)
        if (is_within(rel, prefix)) return true;
      return false;
    });
  }
}

FolderLock::FolderLock(const fs::path& dir) {
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) fail("{}: cannot open the output folder: {}", dir.string(), std::strerror(errno));
  while (::flock(fd_, LOCK_EX) != 0)
    if (errno != EINTR) fail("{}: cannot lock the output folder: {}", dir.string(),
                             std::strerror(errno));
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

void remove_publish_debris(const Published& published) {
  for (const auto& [dir, names] : published) {
    std::error_code ec;
    std::vector<fs::path> debris;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      const auto at = name.find(".tmp.");
      if (at != std::string::npos && names.count(name.substr(0, at)) != 0)
        debris.push_back(e.path());
    }
    for (const auto& d : debris) fs::remove_all(d, ec);
  }
}


void materialise(Cache& cache, const Node& n, const NodeResult& r, const fs::path& dir,
                 bool durable) {
  for (const auto& o : n.outputs) {
    // Absolute, so the relative link target is computed between two absolute folders.
    const fs::path object = fs::absolute(cache.object_path(r.outputs.at(o))).lexically_normal();
    const fs::path dest = materialised_path(fs::absolute(dir), n.id, o).lexically_normal();
    std::error_code ec;
    fs::create_directories(dest.parent_path(), ec);
    if (ec) fail("{}: cannot create folder: {}", dest.parent_path().string(), ec.message());
    if (is_dir_output(o)) {
      replace_folder(cache, object, dest, Placement::symlink, durable,
                     [](const fs::path& rel) { return rel == kSnakemakeFlag; });
    } else if (!is_placed(object, dest, Placement::symlink)) {
      const fs::path tmp = temporary_path_beside(dest);
      place(object, tmp, Placement::symlink);
      fs::rename(tmp, dest, ec);
      if (ec) {
        std::error_code ec2;
        fs::remove(tmp, ec2);
        fail("{}: cannot move the output into place: {}", dest.string(), ec.message());
      }
    }
    remove_publish_debris({{dest.parent_path(), {dest.filename().string()}}});
  }
}

void check_declaration(const Node& n, const fs::path& dir) {
  const fs::path path = materialised_path(dir, n.id, ".params");
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  if (read_file_text(path) != node_declaration(n))
    fail(
        "{}: node '{}' is planned differently from when this workflow was exported (its "
        "params, stage version or inputs changed); export the workflow again",
        path.string(), n.id);
}

}  // namespace relight::core
