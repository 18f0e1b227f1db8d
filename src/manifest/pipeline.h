#pragma once
/// The pipeline manifest (YAML): which stages run with which params, the env maps to relight
/// with, and the outputs. Decoded into plain structs whose every value keeps its source
/// location. The contract for the file format is schemas/pipeline.schema.json.
/// Paths are resolved relative to the manifest's folder.
#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "manifest/located.h"

namespace relight::manifest {

/// What kind of capture the pipeline relights.
enum class PipelineKind { light_stage, office_room, free_form, simulated_office };

/// Name as written in manifests ("light_stage", "office_room", "free_form",
/// "simulated_office").
const char* pipeline_kind_name(PipelineKind kind);

/// One entry of `stages:`: a stage kind and its params. The params are kept as JSON (the
/// stage validates them itself, stages/params.h) with the place each key was written, so a
/// stage's error can point at the line.
struct StageParams {
  Located<std::string> kind;  ///< the key under `stages:` (a stage kind name)
  nlohmann::json params = nlohmann::json::object();  ///< the mapping under it ({} when empty)
  std::map<std::string, Loc> param_locs;             ///< top-level param key -> where its value is
  Loc loc;                                           ///< the params mapping itself

  /// Where `key` was written, or `loc` when the key was not written.
  const Loc& where(const std::string& key) const;
};

/// How relit frames are normalised (thesis 4.2.4).
enum class Normalise {
  max_channel_sum,  ///< divide the weights by the largest per-channel weight sum
  none,             ///< keep radiometric values
};

/// Rendering settings.
struct Render {
  std::vector<Located<std::filesystem::path>> envmaps;  ///< lat-long env maps (resolved)
  /// Lat-long size [W, H] (pixels, W = 2H) env maps are resampled to; unset = as loaded.
  std::optional<Located<std::array<int, 2>>> working_resolution;
  /// Rotation angles about +y in degrees: `rotations: N` gives 360 k / N for k = 0..N-1, a
  /// list gives its angles. Default: one frame at 0.
  Located<std::vector<double>> rotations{{0.0}, {}};
  Located<double> exposure_stops{0.0, {}};  ///< exposure change of the relit frames (f-stops)
  Located<Normalise> normalise{Normalise::max_channel_sum, {}};
  /// Scale of the object images in (0, 1] (1 = capture resolution): the stack's images (after
  /// linearisation), the object mask, the relit frames and the background are that size; probes
  /// and env maps are not affected.
  Located<double> image_scale{1.0, {}};
  Loc loc;
};

/// EXR sample type of written frames.
enum class ExrOutput { half, float32 };
/// Whether to encode a video of the frames (auto: when ffmpeg is present and frames > 1).
enum class VideoOutput { automatic, yes, no };

/// What is written.
struct Outputs {
  Located<ExrOutput> exr{ExrOutput::half, {}};             ///< written as `half` or `float`
  Located<bool> png{true, {}};                             ///< tone-mapped PNG per frame
  Located<VideoOutput> video{VideoOutput::automatic, {}};  ///< written as auto, true, false
  Located<bool> contact_sheet{true, {}};                   ///< one image of all frames
  Loc loc;
};

/// A decoded pipeline manifest.
struct PipelineManifest {
  std::filesystem::path file;    ///< the manifest as given
  std::filesystem::path folder;  ///< folder relative paths are resolved from
  Located<PipelineKind> kind{PipelineKind::office_room, {}};  ///< the `pipeline:` value
  Located<std::string> description;
  std::vector<StageParams> stages;  ///< in the order written
  Render render;
  Outputs outputs;
  /// Warnings found while checking (e.g. an LDR env map); `run` logs them.
  std::vector<Problem> warnings;

  /// The params of stage kind `kind`, or nullptr when the pipeline does not list it.
  const StageParams* stage(const std::string& kind) const;
};

/// Decodes and checks the pipeline manifest at `path` after applying `overrides` (each
/// "key.path=value", as given to --set; see overrides.h). Every problem is added to
/// `problems`; returns the manifest when none was found. Never throws for user errors.
std::optional<PipelineManifest> check_pipeline(const std::filesystem::path& path,
                                               Problems& problems,
                                               const std::vector<std::string>& overrides = {});

/// Like check_pipeline, but throws UserError listing every problem when there is any.
PipelineManifest load_pipeline(const std::filesystem::path& path,
                               const std::vector<std::string>& overrides = {});

}  // namespace relight::manifest
