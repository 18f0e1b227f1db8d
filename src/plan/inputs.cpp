#include "plan/inputs.h"

#include <spdlog/spdlog.h>

#include <string>

#include "base/error.h"
#include "io/exif.h"
#include "synth/truth_stage.h"

namespace relight::plan {

namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;

/// Adds the EXIF exposure of `picture` to `exif` when it has a readable EXIF block.
void read_exif_into(const std::filesystem::path& picture,
                    std::map<std::filesystem::path, math::ExposureSettings>& exif) {
  if (exif.count(picture)) return;
  try {
    const io::ExifExposure e = io::read_exif(picture);
    if (auto w = io::exif_library_warning(picture, e)) spdlog::warn("{}", *w);
    exif[picture] = {e.exposure_time, e.f_number, e.iso};
  } catch (const UserError&) {
    // No readable EXIF block: the manifest (or the defaults) decide.
  }
}

/// The office capture named by stages.simulate.office, resolved from the pipeline's folder.
CaptureManifest load_office(const PipelineManifest& pipeline) {
  const manifest::StageParams* sp = pipeline.stage("simulate");
  if (sp == nullptr || !sp->params.contains("office") || !sp->params["office"].is_string())
    fail(
        "{}: stages.simulate.office: expected the office capture manifest whose probes light the "
        "simulation (e.g. stages: {{simulate: {{office: office/capture.yaml}}}})",
        sp ? sp->loc.str() : pipeline.kind.loc.str());
  std::filesystem::path office = sp->params["office"].get<std::string>();
  if (office.is_relative()) office = pipeline.folder / office;
  if (!std::filesystem::exists(office))
    fail("{}: stages.simulate.office: file not found: {}", sp->where("office").str(),
         office.string());
  CaptureManifest oc = manifest::load_capture(office);
  if (oc.conditions.empty())
    fail("{}: stages.simulate.office: {} has no conditions (expected an office-room capture)",
         sp->where("office").str(), office.string());
  for (const Condition& c : oc.conditions)
    if (!c.probe)
      fail(
          "{}: condition '{}' of the office capture has no probe; the simulation needs every "
          "condition's probe",
          c.loc.str(), c.id.value);
  return oc;
}

/// The synth capture kind whose scale table the pipeline's truth nodes read.
const char* truth_capture_kind(manifest::PipelineKind kind) {
  switch (kind) {
    case manifest::PipelineKind::office_room:
      return "office_room";
    case manifest::PipelineKind::free_form:
      return "free_form";
    case manifest::PipelineKind::light_stage:
    case manifest::PipelineKind::simulated_office:  // truth of the dense (light-stage) method
      break;
  }
  return "light_stage";
}

}  // namespace

PlanInputs read_plan_inputs(const PipelineManifest& pipeline, const CaptureManifest& capture) {
  PlanInputs in;
  for (const Condition& c : capture.conditions)
    for (std::size_t k = 0; k < c.brackets.size(); ++k) {
      const manifest::Bracket& b = c.brackets[k];
      if (k == 0 || (b.shutter && !b.shutter_from_exif)) read_exif_into(b.image.value, in.exif);
    }
  if (capture.ground_truth) {
    const std::filesystem::path f = synth::truth_scale_table(
        capture.ground_truth->scene.value, truth_capture_kind(pipeline.kind.value));
    if (std::filesystem::exists(f)) in.truth_scale = f;
  }
  if (pipeline.kind.value == manifest::PipelineKind::simulated_office)
    in.office = load_office(pipeline);
  return in;
}

math::ExposureSettings exif_of(const PlanInputs& inputs, const std::filesystem::path& picture) {
  const auto it = inputs.exif.find(picture);
  return it == inputs.exif.end() ? math::ExposureSettings{} : it->second;
}

}  // namespace relight::plan
