#pragma once
/// Where the manifest harnesses write each input: a folder three levels below the scratch
/// folder, with links to the repository's sample data at every level, so the relative paths
/// the seed manifests use resolve to real files ("../../../captures/sample/..." from
/// tests/manifests/valid, "../captures/..." from pipelines/, "images/..." from a capture's own
/// folder, "envmaps/..." from pipelines/), and the loaders get past "file not found" into the
/// checks of images, masks, tables and env maps.
#include <filesystem>
#include <system_error>

#include "fuzz_util.h"

namespace relight::fuzz {

/// The folder the manifest under test is written to (created with its links on first use).
inline const std::filesystem::path& manifest_dir() {
  static const std::filesystem::path leaf = [] {
    namespace fs = std::filesystem;
    const fs::path repo = RELIGHT_SOURCE_DIR;
    const fs::path root = scratch_dir();
    const fs::path dir = root / "a" / "b" / "c";
    fs::create_directories(dir);
    std::error_code ec;
    for (const fs::path& level : {root, root / "a", root / "a" / "b"})
      for (const char* top : {"captures", "pipelines", "tests", "schemas"})
        fs::create_directory_symlink(repo / top, level / top, ec);
    fs::create_directory_symlink(repo / "captures/sample/images", dir / "images", ec);
    fs::create_directory_symlink(repo / "captures/sample/masks", dir / "masks", ec);
    fs::create_directory_symlink(repo / "pipelines/envmaps", dir / "envmaps", ec);
    fs::create_directory_symlink(repo / "tests/manifests/valid/data", dir / "data", ec);
    return dir;
  }();
  return leaf;
}

}  // namespace relight::fuzz
