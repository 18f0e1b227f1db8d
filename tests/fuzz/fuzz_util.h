#pragma once
/// Shared by the libFuzzer harnesses (tests/fuzz/*.cpp): every reader under test takes a path,
/// so each input is written to a scratch file of this process first. The scratch folder is
/// private to the process (libFuzzer's -jobs/-fork run several) and removed at exit.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

namespace relight::fuzz {

/// The process's scratch folder (created on first use, under RELIGHT_FUZZ_SCRATCH when set
/// (scripts/fuzz sets it, and empties it, since a crashing process leaves its folder), else
/// under /dev/shm when it exists so the per-input writes stay in memory, else TMPDIR or /tmp).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::string base = std::getenv("RELIGHT_FUZZ_SCRATCH") ? std::getenv("RELIGHT_FUZZ_SCRATCH") : "";
    if (base.empty() && std::filesystem::is_directory("/dev/shm")) base = "/dev/shm";
    if (base.empty()) base = std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp";
    std::string templ = base + "/relight-fuzz-XXXXXX";
    if (!mkdtemp(templ.data())) {
      std::perror("relight fuzz: mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return std::filesystem::path(templ);
  }();
  return dir;
}

/// Writes `size` bytes to `path` (replacing it).
inline void write_bytes(const std::filesystem::path& path, const std::uint8_t* data,
                        std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "relight fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

/// A broken invariant of the code under test (not a user error): report and abort, so that
/// libFuzzer saves the input as a crash.
[[noreturn]] inline void invariant_failed(std::string_view what) {
  std::fprintf(stderr, "relight fuzz: invariant broken: %.*s\n", static_cast<int>(what.size()),
               what.data());
  std::abort();
}

}  // namespace relight::fuzz
