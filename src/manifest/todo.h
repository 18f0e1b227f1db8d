#pragma once
/// Internal to src/manifest: values left as `TODO` in a manifest (what `relight-pipeline init`
/// writes for anything it could not decide). Each is an error at its line, with the comment
/// written after it on that line (init says there what to fill in).
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "manifest/decode.h"

namespace relight::manifest::detail {

/// The plain scalar that marks an undecided value.
inline constexpr const char* kTodo = "TODO";

/// Adds a problem for every plain `TODO` scalar under `root` ("conditions[0].probe.circle:
/// still TODO (left by `relight-pipeline init`): <the line's comment>"). Returns how many.
std::size_t report_todos(const YAML::Node& root, const std::filesystem::path& file, Reader& r);

}  // namespace relight::manifest::detail
