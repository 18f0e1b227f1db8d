#pragma once
/// The office-room planner's building blocks (src/plan/office_room.cpp), for planners that
/// reuse the office method on other inputs (e.g. a simulated office capture made from a dense
/// one): plan_office_relighting plans everything after HDR, scaling and subtraction.
#include <filesystem>
#include <optional>
#include <vector>

#include "plan/builder.h"
#include "plan/plan.h"
#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"

namespace relight::plan {

/// The processed per-condition inputs of the relighting part, in condition order.
struct OfficeRelightInputs {
  std::vector<const manifest::Condition*> conditions;  ///< ids, manual lights, mask owners
  std::vector<core::InputRef> objects;  ///< object images (HDR, scaled, subtracted), linear
  std::vector<core::InputRef> probes;   ///< lat-long probes, processed the same way
  int dark_index = -1;                  ///< the dark room's index (residual mask), or -1
  /// Image scale the stack reduces `objects` by (render.image_scale for capture-resolution
  /// images; 1 when they are already at the working scale, e.g. simulated from a reduced stack).
  double image_scale = 1.0;
  /// Synth's radiance -> image scale table for the truth nodes (PlanInputs::truth_scale).
  std::optional<std::filesystem::path> truth_scale;
  /// Whether stages.integrate is the office method's (eq. 5.7/5.8 of Voronoi cells); false
  /// when the section belongs to another method of the pipeline (simulated office: the dense
  /// light-stage relighting), and the office cells are integrated point-wise.
  bool integrate_section = true;
};

/// Plans the relighting of `in` under every env map of `pipeline`: stack, lighting basis
/// (capture.mask_sets masks, or Voronoi cells of find_lights directions), optimise (when the
/// pipeline lists it), relight, background and frames, and for captures with ground_truth the
/// truth/evaluate nodes (metrics.json). Weights are in probe units by default
/// (lighting_basis.units), so relit frames are in the capture's radiance units. Node ids:
/// stack, lights, cells/<env>, basis/<env>, optimise/<env>, relight/<env>, ... Throws
/// UserError for params the office method does not support.
void plan_office_relighting(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                            const manifest::CaptureManifest& capture,
                            const OfficeRelightInputs& in);

/// The whole office-room pipeline (HDR merge, exposure and colour scaling, subtraction, then
/// plan_office_relighting).
Plan plan_office_room(const manifest::PipelineManifest& pipeline,
                      const manifest::CaptureManifest& capture, const PlanInputs& inputs);

}  // namespace relight::plan
