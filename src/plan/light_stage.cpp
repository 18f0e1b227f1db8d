// The light-stage planner (thesis chapter 4): turns a light-stage capture and a light_stage
// pipeline into the stage graph
//
//   directions ─┬─────────────── cells/<env> ── weights/<env> ── relight/<env> ── background/<env>
//   stack ──────┼──────────────────────────────────────────────┘                      │
//               └── evaluate/leave_one_light_out                              frames/<env>
//
// plus, for synthetic captures with ground_truth, truth/<env> (synth stage `truth`: the analytic
// scene under cells/<env>'s envmap.exr, rotated by weights/<env>'s angles) and
// evaluate/truth/<env> (relight/<env> vs truth within the object mask -> metrics.json),
// split so that what a change touches is what reruns: the rotation count is a param of
// weights/<env> only, so changing it recomputes weights, relit frames, background and frames,
// but neither the stack nor the cells (issue 5, item 6). With an object mask (and the
// background composited, which replaces every other pixel) the stack stores only the object's
// pixels: its pixels.rla goes with stack.rla to relight and evaluate (input "pixels").
// render.image_scale is a param of the stack, background and evaluate nodes only (the nodes
// that read object images or the object mask): changing it reruns those and relight/frames
// (their input changes), never directions, cells or weights; the truth stays at capture
// resolution.
#include <string>
#include <vector>

#include "artifacts/near_geometry_json.h"
#include "base/error.h"
#include "plan/basis_relight.h"
#include "plan/builder.h"
#include "plan/common.h"
#include "plan/plan.h"
#include "plan/stack.h"
#include "plan/voronoi_relight.h"

namespace relight::plan {

using nlohmann::json;

Plan plan_light_stage(const manifest::PipelineManifest& pipeline,
                      const manifest::CaptureManifest& capture, const PlanInputs& inputs) {
  if (!capture.light_stage)
    fail("{}: a light_stage pipeline needs a capture with a light_stage section, but {} has none",
         pipeline.kind.loc.str(), capture.file.string());
  const manifest::LightStage& ls = *capture.light_stage;
  Plan plan;
  NodeBuilder b(plan.graph);
  const std::string ls_loc = ls.loc.str();

  // Light directions and intensities.
  std::vector<Slot> dir_slots = {{"directions", {core::source(ls.directions.value)}}};
  if (ls.intensities) dir_slots.push_back({"intensities", {core::source(ls.intensities->value)}});
  json dir_params = {{"convention", ls.convention.value == manifest::DirectionConvention::from_object
                                        ? "from_object"
                                        : "toward_object"},
                     {"count", static_cast<int>(ls.images.size())}};
  if (ls.positions && ls.geometry) {  // near lights (math/near_light.h)
    dir_params["geometry"] = artifacts::near_geometry_to_json(ls.geometry->value);
  }
  const NodeHandle directions =
      b.add("light_directions", "directions", dir_params, std::move(dir_slots), ls_loc);

  // The stack: one linearised, channel-planar array of every image (only the object's pixels
  // with an object mask and the background composited: less memory, and relighting multiplies
  // only those pixels).
  const bool compact = decide_compact_stack(plan, pipeline, capture);
  std::vector<core::InputRef> images;
  for (const auto& im : ls.images) images.push_back(core::source(im.value));
  const NodeHandle stack =
      add_stack(b, pipeline, capture,
                {{"gamma", ls.gamma.value}, {"image_scale", pipeline.render.image_scale.value}},
                std::move(images), compact, ls_loc);

  // Per env map: cells, the weights of every rotation (the rotation count is a param of
  // weights/<env> only), relight, background, frames, and for synthetic captures truth frames
  // in the relit frames' units, compared with the object-only relit frames within the object
  // mask (the synth light stage records the radiance -> image scale next to the scene).
  add_relighting(b, plan, pipeline, capture, "light-stage", directions, stack,
                         inputs.truth_scale);

  // Leave-one-light-out works on any light-stage capture (no ground truth needed).
  if (pipeline.stage("evaluate") != nullptr && ls.images.size() >= 2) {
    json p = section(pipeline, "evaluate");
    p["mode"] = "leave_one_light_out";
    p["image_scale"] = pipeline.render.image_scale.value;
    std::vector<Slot> slots = {{"stack", {stack.out("stack")}},
                               {"lights", {directions.out("directions")}},
                               {"pixels", pixels_of(stack)}};
    if (capture.object_mask)
      slots.push_back({"mask", {core::source(capture.object_mask->value)}});
    const NodeHandle n = b.add("evaluate", "evaluate/leave_one_light_out", p, std::move(slots),
                               where(pipeline, "evaluate"));
    b.publish(n, "metrics", "leave_one_light_out.json");
  }
  return plan;
}

}  // namespace relight::plan
