#pragma once
/// The contract between the executor and a stage kind. A stage is a pure function of its
/// input files and its params: it reads the files named in `inputs`, writes every output it
/// declares into `output_dir`, and never touches the manifest, the cache or the terminal.
/// The executor (src/core, bridged in src/cli) decides where those folders are.
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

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

/// What an input slot or an output holds. One value per kind of file a stage writes, so
/// that a planner can check that an output fits the slot it feeds.
enum class ArtifactType {
  image,         ///< a linear image (EXR, or any format io::read_image reads)
  envmap,        ///< a lat-long environment map (linear RGB, width = 2 height)
  preview,       ///< an 8-bit display PNG (not read by stages)
  table,         ///< a JSON report or table (hdr_merge.json, metrics.json, lights.json, ...)
  stack,         ///< stack.rla: the reflectance field, channel-planar
  pixel_list,    ///< pixels.rla: the object pixels of a compacted stack
  light,         ///< light.json: one light direction (highlight_direction)
  directions,    ///< directions.json: a light set (directions and intensities)
  cells,         ///< cells.rla: the Voronoi cell index of every env-map pixel
  masks,         ///< masks.rla: the lighting-basis masks
  weights,       ///< weights.rla: per frame, per light RGB weights
  angles,        ///< weights.json: the rotations and normalisation of a weights.rla
  frames,        ///< a folder of frames (frames.json + NNNN.exr, ...)
  background_table,  ///< background/: each frame pixel's env-map tap (stages/background.h)
  scene,         ///< a synth scene file (ground truth)
  capture_file,  ///< a file of the capture in its own format (light-stage directions, ...)
};

/// How many files a slot takes: one (exactly 1), optional (0 or 1), many (>= 1), any (>= 0).
enum class Arity { one, optional, many, any };

/// An input slot: its name (the key of StageIO::inputs), arity and artifact type.
struct SlotDecl {
  std::string_view name;
  Arity arity;
  ArtifactType type;
};

/// An output: its name (how planners refer to it), its file in the output folder
/// ("radiance.exr"; a folder's name ends in '/'), its type, and whether the stage may not
/// write it (e.g. pixels.rla only for a compacted stack). An `indexed` output is a family of
/// files, one per index k, whose `file` is a fmt pattern ("scaled_{}.exr"): see file_of.
struct OutputDecl {
  std::string_view name;
  std::string_view file;
  ArtifactType type;
  bool optional = false;
  bool indexed = false;
  /// The file of index k of an indexed output (the file itself otherwise).
  std::string file_of(int k) const;
};

enum class ParamType { number, integer, boolean, text, choice, array, object };

/// A parameter. `default_json` is the JSON text of its default ("" when it has none: then
/// the stage or the planner gives it, or the stage works without it). Numbers and integers
/// lie in [lo, hi], or (lo, hi] with lo_open, [lo, hi) with hi_open. `choices` lists the
/// values of a choice, '|'-separated. `user` params are the keys of stages.<kind> in
/// schemas/pipeline.schema.json (with the same default, range and choices, checked by a
/// unit test); the others are set by the planner. A `planner` param is a user key read by
/// the planner (it shapes the graph) that never reaches the stage's run function.
struct ParamDecl {
  std::string_view name;
  ParamType type;
  std::string_view default_json = "";
  double lo = -1e308;
  double hi = 1e308;
  bool lo_open = false;
  bool hi_open = false;
  std::string_view choices = "";
  bool user = false;
  std::string_view doc = "";
  bool planner = false;
};

/// A stage kind: its name as written in pipelines, a version that is bumped whenever its
/// output for the same inputs changes (it is part of every node key), its input slots, its
/// outputs, its params, and its entry point. Each stage file defines its kind with
/// RELIGHT_STAGE_KIND (below); the table of every kind is generated from those markers.
struct StageKind {
  std::string_view name;
  int version;
  std::span<const SlotDecl> inputs;
  std::span<const OutputDecl> outputs;
  std::span<const ParamDecl> params;
  StageFn run;

  /// The declaration called `name`, or nullptr.
  const SlotDecl* slot(std::string_view name) const;
  const OutputDecl* output(std::string_view name) const;
  const ParamDecl* param(std::string_view name) const;
};

/// Every stage kind the pipeline knows, sorted by name: a table generated at build time
/// (cmake/stage_table.cmake) from the RELIGHT_STAGE_KIND markers of the stage files.
std::span<const StageKind* const> stage_kinds();

/// The kind called `name`, or nullptr.
const StageKind* find_stage_kind(std::string_view name);

}  // namespace relight::stages

/// Defines the stage kind `kind` of this file: `RELIGHT_STAGE_KIND(hdr_merge) = {...};` at
/// namespace scope. The symbol has C linkage so that the generated table can name it
/// whatever namespace the stage file uses; the build scans for this marker, one per file
/// (write it at the start of a line).
#define RELIGHT_STAGE_KIND(kind)                                           \
  extern "C" const ::relight::stages::StageKind relight_stage_kind_##kind; \
  extern "C" const ::relight::stages::StageKind relight_stage_kind_##kind
