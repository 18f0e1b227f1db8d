#pragma once
// Helpers shared by the artifact tests: the io tests' scratch folder, byte helpers and
// user_error, plus short files and the "FILE: ..." form of the messages.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "../io/io_test_util.h"

namespace relight::artifacts::test {

using io::test::read_bytes;
using io::test::ScratchDir;
using io::test::user_error;
using io::test::write_bytes;

/// Cuts `p` to its first `keep` bytes (a short file: an interrupted copy or write).
inline void truncate_to(const std::filesystem::path& p, std::size_t keep) {
  const std::string bytes = read_bytes(p);
  REQUIRE(keep < bytes.size());
  write_bytes(p, bytes.substr(0, keep));
}

/// True when `message` starts with the file's path (the project's error form "FILE: ...").
inline bool names_file(const std::string& message, const std::filesystem::path& file) {
  return message.rfind(file.string() + ":", 0) == 0;
}

}  // namespace relight::artifacts::test
