#include "plan/plan.h"

#include <vector>

#include "base/error.h"
#include "base/strings.h"
#include "stages/stage.h"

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
constexpr PipelinePlanner kPlanners[] = {
    {manifest::PipelineKind::light_stage, nullptr},  // sentinel so the table is never empty
    {manifest::PipelineKind::light_stage, plan_light_stage},
    {manifest::PipelineKind::office_room, plan_office_room},
    {manifest::PipelineKind::free_form, plan_free_form},
    {manifest::PipelineKind::simulated_office, plan_simulated_office},
};
}  // namespace

std::span<const PipelinePlanner> pipeline_planners() {
  return {kPlanners + 1, std::size(kPlanners) - 1};
}

bool have_pipeline_planners() { return !pipeline_planners().empty(); }

Plan plan_pipeline(const manifest::PipelineManifest& pipeline,
                   const manifest::CaptureManifest& capture) {
  return plan_pipeline(pipeline, capture, read_plan_inputs(pipeline, capture));
}

Plan plan_pipeline(const manifest::PipelineManifest& pipeline,
                   const manifest::CaptureManifest& capture, const PlanInputs& inputs) {
  for (const auto& p : pipeline_planners()) {
    if (p.kind != pipeline.kind.value) continue;
    Plan plan = p.plan(pipeline, capture, inputs);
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

core::Node stage_node(std::string id, std::string_view kind, nlohmann::json params,
                      std::string location) {
  const stages::StageKind* k = stages::find_stage_kind(kind);
  if (k == nullptr) {
    std::vector<std::string> names;
    for (const stages::StageKind* s : stages::stage_kinds()) names.emplace_back(s->name);
    fail("{}: unknown stage kind '{}'{}", location.empty() ? std::string("pipeline") : location,
         kind, did_you_mean(kind, names));
  }
  core::Node n;
  n.id = std::move(id);
  n.kind = std::string(kind);
  n.version = k->version;
  n.params = std::move(params);
  n.location = std::move(location);
  return n;
}

}  // namespace relight::plan
