#pragma once
/// The contract between the executor and a stage kind. A stage is a pure function of its
/// input files and its params: it reads the files named in `inputs`, writes every output it
/// declares into `output_dir`, and never touches the manifest, the cache or the terminal.
/// The executor (src/core, bridged in src/cli) decides where those folders are.
#include <filesystem>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace relight::stages {

/// What a running stage sees.
struct StageIO {
  nlohmann::json params;  ///< canonical JSON of the node's params (already defaulted)
  /// Input files by slot name; a slot may hold several files (e.g. one image per condition).
  std::map<std::string, std::vector<std::filesystem::path>> inputs;
  std::filesystem::path output_dir;  ///< empty folder; outputs are written as output_dir/name
  /// Progress of a long stage in [0, 1], with a short label ("frame 12/360"). May be empty.
  std::function<void(double fraction, const std::string& what)> progress;

  /// The single file of slot `name`; throws UserError when the slot is missing or holds
  /// several files.
  const std::filesystem::path& input(const std::string& name) const;
  /// Every file of slot `name` (empty when the slot is absent).
  const std::vector<std::filesystem::path>& input_list(const std::string& name) const;
  /// Where to write output `name` (a file name with its extension, e.g. "radiance.exr").
  std::filesystem::path output(const std::string& name) const { return output_dir / name; }
  void report(double fraction, const std::string& what) const {
    if (progress) progress(fraction, what);
  }
};

using StageFn = void (*)(const StageIO&);

/// A stage kind: its name as written in pipelines, a version that is bumped whenever its
/// output for the same inputs changes (it is part of every node key), and its entry point.
struct StageKind {
  std::string_view name;
  int version;
  StageFn run;
};

/// Every stage kind the pipeline knows (a constant table in registry.cpp).
std::span<const StageKind> stage_kinds();

/// The kind called `name`, or nullptr.
const StageKind* find_stage_kind(std::string_view name);

}  // namespace relight::stages
