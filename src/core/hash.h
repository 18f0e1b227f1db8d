#pragma once
/// Content hashing for the cache: xxh3-128 (xxHash) digests written as 32 lowercase hex
/// characters. Used for node keys, file contents and directory trees.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace relight::core {

/// Incremental xxh3-128 hasher. Fields fed through add_field() are length-prefixed, so
/// ("ab", "c") and ("a", "bc") hash differently.
class Hasher {
 public:
  Hasher();
  ~Hasher();
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;

  /// Feeds raw bytes.
  void add_bytes(const void* data, std::size_t size);
  /// Feeds a length-prefixed field (use this for every structured value).
  void add_field(std::string_view text);
  /// Feeds a 64-bit integer (little-endian).
  void add_u64(std::uint64_t value);
  /// The digest of everything fed so far, as 32 hex characters.
  std::string hex() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// xxh3-128 hex digest of `text`.
std::string hash_text(std::string_view text);

/// xxh3-128 hex digest of a file's bytes, read in blocks. Throws UserError naming the file when
/// it cannot be read.
std::string hash_file(const std::filesystem::path& path);

/// Digest of a directory tree: over its regular files in sorted order of their relative paths
/// (generic form), each as (relative path, size, bytes). Empty folders do not count. Throws
/// UserError when the tree holds something other than files and folders (e.g. a symlink) or
/// cannot be read.
std::string hash_tree(const std::filesystem::path& dir);

}  // namespace relight::core
