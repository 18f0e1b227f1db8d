#include "plan/plan.h"

#include <vector>

#include "base/error.h"
#include "base/strings.h"
#include "plan/hdr.h"
#include "plan/stage_use.h"

namespace relight::plan {

// Each planner file (<kind>.cpp) defines its entry point; declare it here and add one row to
// the table below. (declarations: Plan plan_<kind>(const manifest::PipelineManifest&,
// const manifest::CaptureManifest&, const PlanInputs&);)
Plan plan_light_stage(const manifest::PipelineManifest&, const manifest::CaptureManifest&,
                 const PlanInputs&);
Plan plan_office_room(const manifest::PipelineManifest&, const manifest::CaptureManifest&,
                 const PlanInputs&);
Plan plan_free_form(const manifest::PipelineManifest&, const manifest::CaptureManifest&,
                 const PlanInputs&);
Plan plan_simulated_office(const manifest::PipelineManifest&, const manifest::CaptureManifest&,
                 const PlanInputs&);

namespace {
using namespace std::string_view_literals;

// The stages.<kind> sections each pipeline reads (every other one is refused: stage_use.h).
constexpr std::string_view kLightStageUses[] = {"stack",  "integrate", "relight", "background",
                                                "frames", "evaluate",  "basis"};
constexpr std::string_view kOfficeRoomUses[] = {
    "hdr_merge", "colour_scale", "subtract", "probe_unwrap", "find_lights", "lighting_basis",
    "integrate", "stack",        "optimise", "relight",      "background",  "frames"};
constexpr std::string_view kFreeFormUses[] = {"highlight_direction", "hdr_merge", "stack",
                                              "integrate",           "relight",   "background",
                                              "frames",              "basis"};
constexpr std::string_view kSimulatedOfficeUses[] = {
    "simulate",    "stack",          "integrate", "relight",  "background", "frames",
    "evaluate",    "probe_unwrap",   "subtract",  "optimise", "find_lights",
    "lighting_basis"};

constexpr PipelinePlanner kPlanners[] = {
    {manifest::PipelineKind::light_stage, nullptr, {}},  // sentinel: the table is never empty
    {manifest::PipelineKind::light_stage, plan_light_stage, kLightStageUses},
    {manifest::PipelineKind::office_room, plan_office_room, kOfficeRoomUses},
    {manifest::PipelineKind::free_form, plan_free_form, kFreeFormUses},
    {manifest::PipelineKind::simulated_office, plan_simulated_office, kSimulatedOfficeUses},
};
}  // namespace

std::span<const PipelinePlanner> pipeline_planners() {
  return {kPlanners + 1, std::size(kPlanners) - 1};
}

const PipelinePlanner* find_planner(manifest::PipelineKind kind) {
  for (const auto& p : pipeline_planners())
    if (p.kind == kind) return &p;
  return nullptr;
}

bool have_pipeline_planners() { return !pipeline_planners().empty(); }

Plan plan_pipeline(const manifest::PipelineManifest& pipeline,
                   const manifest::CaptureManifest& capture) {
  require_stage_use(pipeline);
  return plan_pipeline(pipeline, capture, read_plan_inputs(pipeline, capture));
}

Plan plan_pipeline(const manifest::PipelineManifest& pipeline,
                   const manifest::CaptureManifest& capture, const PlanInputs& inputs) {
  for (const auto& p : pipeline_planners()) {
    if (p.kind != pipeline.kind.value) continue;
    require_stage_use(pipeline);
    Plan plan = p.plan(pipeline, capture, inputs);
    if (capture.camera.response_from_raw)  // recorded in run.json's planner notes
      plan.decisions["camera.response"] = {
          {"value", "linear"}, {"reason", "the brackets are camera RAW files, read linear"}};
    share_camera_response(plan, capture);  // one calibrated response per camera
    plan.graph.validate();
    return plan;
  }
  std::vector<std::string> known;
  for (const auto& p : pipeline_planners())
    known.emplace_back(manifest::pipeline_kind_name(p.kind));
  fail("{}: unknown pipeline kind '{}' (known: {})", pipeline.kind.loc.str(),
       manifest::pipeline_kind_name(pipeline.kind.value),
       known.empty() ? std::string("none yet") : join(known, ", "));
}

}  // namespace relight::plan
