#pragma once
/// `validate`: which kind of manifest a file is, and checking it with every problem reported.
#include <filesystem>
#include <string>
#include <vector>

#include "manifest/located.h"

namespace relight::manifest {

/// What a manifest file holds, from its top-level key.
enum class ManifestKind {
  capture,   ///< top-level key `capture:`
  pipeline,  ///< top-level key `pipeline:`
  unknown,   ///< unreadable, broken YAML, or neither key
};

/// Checks the manifest at `path`: detects its kind from the top-level key (`capture:` or
/// `pipeline:`), then decodes and checks it (structure and meaning). Every problem goes to
/// `problems` (sorted by line); returns the kind (unknown when it could not be told, which
/// is itself a problem). Pipeline `overrides` ("key.path=value") are applied first. Throws
/// only for internal errors (e.g. the pipeline schema cannot be read).
ManifestKind validate_manifest(const std::filesystem::path& path, Problems& problems,
                               const std::vector<std::string>& overrides = {});

}  // namespace relight::manifest
