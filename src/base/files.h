#pragma once
/// Small file helpers used by every area: whole-file reads and crash-safe writes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace relight {

/// Reads a whole file as bytes. Throws UserError naming the file when it cannot be read.
std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path);

/// Reads a whole file as text. Throws UserError naming the file when it cannot be read.
std::string read_file_text(const std::filesystem::path& path);

/// Writes `bytes` to `path` atomically: a temporary file beside it is written, flushed
/// (fsync) and renamed over `path`, so a reader sees the old file or the new one, never a
/// partial one. Creates missing parent folders. Throws UserError on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// A unique temporary path beside `path` (same folder, so a rename is atomic).
/// Writes `bytes` to `path` (created or truncated) without a temporary file or fsync: for files
/// in a stage's own output folder, which the executor flushes and renames into the cache as a
/// whole when the stage has finished. Throws UserError naming the file on failure.
void write_file_plain(const std::filesystem::path& path, std::string_view bytes);

std::filesystem::path temporary_path_beside(const std::filesystem::path& path);

/// True when a file name is one that temporary_path_beside() makes ("NAME.tmp.PID.BITS"):
/// debris of an interrupted write, never a finished file.
bool is_temporary_name(const std::string& name);

}  // namespace relight
