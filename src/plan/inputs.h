#pragma once
/// What planning needs besides the two manifests, read from files BEFORE planning so that the
/// planners themselves do no I/O: the pictures' EXIF exposure data, synth's radiance -> image
/// scale table beside a ground-truth scene, and (simulated_office) the office capture that
/// stages.simulate.office names.
#include <filesystem>
#include <map>
#include <optional>

#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "math/exposure.h"

namespace relight::plan {

/// The files' contents a plan depends on (see read_plan_inputs).
struct PlanInputs {
  /// EXIF exposure of the pictures the planners reconcile with the manifest (each condition's
  /// first object bracket, and every bracket whose shutter the manifest gives), by path. A
  /// picture without a readable EXIF block has no entry.
  std::map<std::filesystem::path, math::ExposureSettings> exif;
  /// For captures with ground_truth: synth's table of the radiance -> image scale beside the
  /// scene (synth::truth_scale_table), when that file exists.
  std::optional<std::filesystem::path> truth_scale;
  /// simulated_office: the office capture named by stages.simulate.office, loaded and checked
  /// (conditions, each with a probe).
  std::optional<manifest::CaptureManifest> office;
};

/// Reads what planning `pipeline` on `capture` needs (PlanInputs). Throws UserError naming the
/// manifest line when stages.simulate.office is missing, not found or not an office capture.
PlanInputs read_plan_inputs(const manifest::PipelineManifest& pipeline,
                            const manifest::CaptureManifest& capture);

/// The EXIF exposure of `picture` in `inputs` (all unset when it has none).
math::ExposureSettings exif_of(const PlanInputs& inputs, const std::filesystem::path& picture);

}  // namespace relight::plan
