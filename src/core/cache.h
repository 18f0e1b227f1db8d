#pragma once
/// The content-addressed cache behind the Executor (layout in executor.h). Every write goes to
/// a temporary file beside its destination, is flushed (fsync) and renamed; records are written
/// after the objects they name, so a process killed at any instant leaves either a complete
/// entry or debris a later run ignores (and wipes while holding the lock).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace relight::core {

class FaultInjector;

/// What the cache knows about one node key: the hashes of its inputs and its outputs.
struct NodeRecord {
  std::string key;
  std::string id;
  std::string kind;
  int version = 0;
  /// Input content hashes per slot (in slot order): file hashes or object names.
  std::vector<std::pair<std::string, std::vector<std::string>>> inputs;
  std::map<std::string, std::string> outputs;  ///< output name -> object name
  double seconds = 0;                          ///< wall time of the stage when it ran
};

/// "The last key of node id X" with what went into it, to explain why X is stale.
struct IdRecord {
  std::string id;
  std::string key;
  std::string kind;
  int version = 0;
  nlohmann::json params;
  std::vector<std::string> outputs;  ///< declared output names
  /// Per slot: (slot name, [(ref description, content hash)...]).
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> inputs;
};

/// A cache folder. Thread-safe where noted (the executor's workers share one Cache).
class Cache {
 public:
  /// Opens (without creating) the cache at `dir`. `faults` may be null. `durable`: fsync files
  /// before renaming them into place (see ExecutorOptions::durable).
  Cache(std::filesystem::path dir, FaultInjector* faults, bool durable = true);
  ~Cache();
  Cache(const Cache&) = delete;
  Cache& operator=(const Cache&) = delete;

  const std::filesystem::path& dir() const { return dir_; }

  /// Creates the folder layout (and CACHEDIR.TAG) when missing. Throws UserError when `dir`
  /// exists, is not empty and is not a relight cache (so `--cache .` cannot litter a project).
  void create();
  /// True when `dir` looks like a relight cache (holds CACHEDIR.TAG written by create()).
  bool exists() const;

  /// Takes the lock (flock on dir/lock) for this object's lifetime: exclusive for whole runs
  /// and `clean`, shared for `run --node` (one-node runs started by a workflow engine run side
  /// by side; they never wipe debris, and every write they make is atomic with a unique
  /// temporary name). When another process holds it in a conflicting mode, prints one
  /// "waiting" line to `status` and retries until `timeout_seconds` have passed, then throws
  /// UserError naming the lock file and the holder's pid. Released by the destructor or by the
  /// kernel when the process dies.
  void lock(double timeout_seconds, std::FILE* status, bool shared = false);

  /// For `clean` and `verify`: false when the folder does not exist (an empty cache), a
  /// UserError "DIR: not a relight cache (no CACHEDIR.TAG); nothing was <done>" when it is not a
  /// cache; else takes the lock (exclusive, printing the wait on stdout) and wipes debris.
  bool open_existing(double lock_timeout_seconds, std::string_view done);

  /// Removes debris of interrupted runs: tmp/ contents and temporary files beside records.
  /// Call only while holding the lock.
  void wipe_debris();

  /// Loads dir/stat-cache.json (a missing or unreadable one is an empty stat cache).
  void load_stat_cache();
  /// Writes the stat cache atomically (only entries for files not modified within the last
  /// second are kept, so a file rewritten within the clock's granularity is rehashed).
  /// `merge`: first adds the entries another process saved meanwhile (for shared-lock runs).
  /// A file that already holds exactly these entries is not rewritten.
  void save_stat_cache(bool merge = false);
  /// Content hash of a source file, from the stat cache when path, size and mtime (ns) match,
  /// else by reading it. Thread-safe. Throws UserError naming the file when it is missing or
  /// unreadable. `update` = false leaves the stat cache untouched (plans).
  std::string source_hash(const std::filesystem::path& path, bool update = true);
  /// Number of source files hashed by reading (not from the stat cache) so far.
  int sources_hashed() const;

  /// Path of object `name` (a file or folder).
  std::filesystem::path object_path(const std::string& name) const;
  /// True when object `name` is present.
  bool has_object(const std::string& name) const;
  /// Whether object `name` is present and its bytes still hash to its name (see
  /// object_matches). Each object is hashed at most once per Cache (one run): later calls
  /// return the first answer. Thread-safe.
  bool verify_object(const std::string& name);
  /// Removes object `name` from objects/ (renamed aside into tmp/ first, so no reader sees half
  /// of it). Thread-safe.
  void evict_object(const std::string& name);
  /// Bytes hashed by verify_object so far.
  std::uint64_t bytes_verified() const;
  /// Moves a finished output (file, or folder when `is_dir`) into objects/ under its content
  /// hash plus the extension of `output_name`; returns the object name. When an intact object
  /// of that name is already present the produced copy is discarded; a damaged one is replaced
  /// (so `--force` repairs it). Thread-safe.
  std::string commit_object(const std::filesystem::path& produced, const std::string& output_name,
                            bool is_dir);

  /// Flushes the objects folder (its new entries) to disk when durable; call before writing a
  /// record that names new objects.
  void sync_objects();

  /// Keys of the node records in nodes/ (temporary files excluded).
  std::vector<std::string> record_keys() const;
  /// The record of node key `key`, or nullopt when absent or unreadable.
  std::optional<NodeRecord> read_record(const std::string& key) const;
  /// Writes the record of `record.key` atomically (call after its objects are committed).
  void write_record(const NodeRecord& record);
  /// The last-key record of node id `id`, or nullopt.
  std::optional<IdRecord> read_id_record(const std::string& id) const;
  /// Writes the last-key record of `record.id` atomically.
  void write_id_record(const IdRecord& record);

  /// A fresh empty folder under tmp/ for a node's outputs.
  std::filesystem::path make_temp_dir(const std::string& key);

  /// Writes `bytes` to `path` atomically (temporary file, fsync when durable, rename),
  /// calling the fault hook at "<point>.partial", "<point>.before_rename" and
  /// "<point>.after_rename". Throws UserError on failure.
  void write_atomic(const std::filesystem::path& path, std::string_view bytes,
                    std::string_view point);
  /// Calls the fault-injection hook (no-op unless compiled with RELIGHT_FAULT_INJECTION).
  void fault(std::string_view point);

 private:
  struct StatEntry {
    std::uint64_t size = 0;
    std::int64_t mtime_ns = 0;
    std::string hash;
  };
  /// The entries of dir/stat-cache.json (empty when missing or unreadable).
  std::map<std::string, StatEntry> read_stat_cache() const;
  std::filesystem::path dir_;
  FaultInjector* faults_;
  bool durable_;
  int lock_fd_ = -1;
  mutable std::mutex mutex_;
  std::map<std::string, StatEntry> stat_;
  int hashed_ = 0;
  std::map<std::string, bool> verified_;  ///< object name -> intact, for verify_object
  std::uint64_t bytes_verified_ = 0;
};

/// Name of the id-record file for node id `id` (ids may hold '/', so they are hashed).
std::string id_record_name(const std::string& id);

/// Modification time of `path` in nanoseconds since the epoch, and its size, via lstat.
/// Returns false when the file does not exist (or is not a regular file).
bool stat_file(const std::filesystem::path& path, std::uint64_t& size, std::int64_t& mtime_ns);

/// Whether the object at `path` holds what its file name `name` says: a file, whose xxh3-128
/// digest is the first 32 characters of `name` (the rest is the output's extension), or a
/// folder whose hash_tree is `name`. False when missing, of another type, or unreadable.
/// `bytes` (optional) receives the number of bytes read.
bool object_matches(const std::filesystem::path& path, const std::string& name,
                    std::uint64_t* bytes = nullptr);

/// fsync()s a file or folder (best effort for folders).
void sync_path(const std::filesystem::path& path);

}  // namespace relight::core
