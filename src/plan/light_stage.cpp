// The light-stage planner (thesis chapter 4): turns a light-stage capture and a light_stage
// pipeline into the stage graph
//
//   directions ─┬─────────────── cells/<env> ── weights/<env> ── relight/<env> ── background/<env>
//   stack ──────┼──────────────────────────────────────────────┘                      │
//               └── evaluate/leave_one_light_out                              frames/<env>
//
// plus, for synthetic captures with ground_truth, truth/<env> (cli stage `truth`: the analytic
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
#include <fmt/format.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "plan/plan.h"
#include "plan/common.h"

namespace relight::plan {

using nlohmann::json;

Plan plan_light_stage(const manifest::PipelineManifest& pipeline,
                      const manifest::CaptureManifest& capture, const PlanInputs& inputs) {
  if (!capture.light_stage)
    fail("{}: a light_stage pipeline needs a capture with a light_stage section, but {} has none",
         pipeline.kind.loc.str(), capture.file.string());
  const manifest::LightStage& ls = *capture.light_stage;
  Plan plan;
  core::Graph& g = plan.graph;
  const std::string ls_loc = ls.loc.str();

  // Light directions and intensities.
  {
    core::Node n =
        stage_node("directions", "light_directions",
                   {{"convention", ls.convention.value == manifest::DirectionConvention::from_object
                                       ? "from_object"
                                       : "toward_object"},
                    {"count", static_cast<int>(ls.images.size())}},
                   ls_loc);
    n.inputs.push_back({"directions", {core::source(ls.directions.value)}});
    if (ls.intensities) n.inputs.push_back({"intensities", {core::source(ls.intensities->value)}});
    n.outputs = {"directions.json"};
    g.add(std::move(n));
  }

  // The stack: one linearised, channel-planar array of every image. When the capture has an
  // object mask and the background is composited (which replaces every pixel outside the
  // mask), the stack holds only the object's pixels (a compacted stack + its pixel list):
  // less memory, and relighting multiplies only those pixels.
  const std::vector<core::InputRef> pixels = decide_compact_stack(plan, pipeline, capture);
  {
    json p = stage_params(pipeline, "stack");
    json params = {{"precision", p.value("precision", "f32")},
                   {"linearise", p.value("linearise", "auto")},
                   {"gamma", ls.gamma.value},
                   {"image_scale", pipeline.render.image_scale.value}};
    core::Node n = stage_node("stack", "stack", params, ls_loc);
    std::vector<core::InputRef> images;
    for (const auto& im : ls.images) images.push_back(core::source(im.value));
    n.inputs.push_back({"images", std::move(images)});
    n.outputs = {"stack.rla"};
    if (!pixels.empty()) {
      n.inputs.push_back({"mask", {core::source(capture.object_mask->value)}});
      n.outputs.push_back("pixels.rla");
    }
    g.add(std::move(n));
  }

  // Per env map: cells, the weights of every rotation (the rotation count is a param of
  // weights/<env> only), relight, background, frames, and for synthetic captures truth frames in
  // the relit frames' units, compared with the object-only relit frames within the object mask.
  // The synth light stage records the radiance -> image scale next to the scene.
  add_voronoi_relighting(plan, pipeline, capture, "light-stage", pixels, inputs.truth_scale);

  // Leave-one-light-out works on any light-stage capture (no ground truth needed).
  json ev = stage_params(pipeline, "evaluate");
  if (pipeline.stage("evaluate") != nullptr && ls.images.size() >= 2) {
    json p = {{"mode", "leave_one_light_out"}, {"image_scale", pipeline.render.image_scale.value}};
    if (ev.contains("interpolation")) p["interpolation"] = ev["interpolation"];
    if (ev.contains("sigma_deg")) p["sigma_deg"] = ev["sigma_deg"];
    core::Node n =
        stage_node("evaluate/leave_one_light_out", "evaluate", p, where(pipeline, "evaluate"));
    n.inputs = {{"stack", {core::output_of("stack", "stack.rla")}},
                {"lights", {core::output_of("directions", "directions.json")}}};
    if (!pixels.empty()) n.inputs.push_back({"pixels", pixels});
    if (capture.object_mask)
      n.inputs.push_back({"mask", {core::source(capture.object_mask->value)}});
    n.outputs = {"metrics.json"};
    g.add(std::move(n));
    g.publish("evaluate/leave_one_light_out", "metrics.json", "leave_one_light_out.json");
  }
  return plan;
}

}  // namespace relight::plan
