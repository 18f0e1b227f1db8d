#pragma once
/// What every reader of a user's file checks before opening it: that it is a regular file
/// (a FIFO would block `run` forever, a device never ends), that a symbolic link loop is
/// called a loop and not "file not found", and the caps on what a manifest or image may ask
/// for (sizes that would take minutes or gigabytes are refused with a message instead).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace relight::io {

/// Largest manifest (capture, pipeline, scene YAML) read: 1 MiB. Real manifests are a few
/// KiB; a 10 MB one took 21 s and 2.4 GB in the YAML parser.
inline constexpr std::uintmax_t kMaxManifestBytes = 1u << 20;
/// Largest light table (directions, intensities): 16 MiB.
inline constexpr std::uintmax_t kMaxTableBytes = 16u << 20;
/// Largest image, in pixels: 2^28 (268 MP; a 16384 x 16384 image is 2^28).
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 28;

/// Why `path` cannot be read as an input, as a phrase ("no such file", "is a FIFO (named
/// pipe), expected a regular file", "is a loop of symbolic links", ...), or nullopt when it is
/// a regular file (after following links) that `what` names ("an image file", ...).
std::optional<std::string> input_file_problem(const std::filesystem::path& path,
                                              const std::string& what = "a file");

/// Throws UserError "PATH: <problem>" when input_file_problem() finds one, and "PATH: is N
/// bytes, more than the limit of M (...)" when the file is larger than `max_bytes`.
void require_input_file(const std::filesystem::path& path, const std::string& what = "a file",
                        std::uintmax_t max_bytes = UINTMAX_MAX);

/// MemAvailable of /proc/meminfo in bytes (what the kernel says can be allocated without
/// swapping), or the address-space limit (ulimit -v) when lower; nullopt when neither is known.
std::optional<std::uint64_t> available_memory_bytes();

/// "1.5 GiB", "300 MiB", "12 KiB" (for messages).
std::string bytes_text(double bytes);

}  // namespace relight::io
