#include "plan/truth.h"

#include <fmt/format.h>

#include "plan/common.h"

namespace relight::plan {

using nlohmann::json;

std::string metrics_name(const manifest::PipelineManifest& pipeline, const std::string& stem,
                         const std::string& e) {
  return pipeline.render.envmaps.size() == 1 ? fmt::format("{}.json", stem)
                                             : fmt::format("{}_{}.json", stem, e);
}

NodeHandle add_truth_evaluation(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                                const manifest::CaptureManifest& capture, const std::string& id,
                                const core::InputRef& frames, std::vector<core::InputRef> truth,
                                const std::string& loc, const std::filesystem::path& to) {
  std::vector<Slot> slots = {{"frames", {frames}}, {"truth", std::move(truth)}};
  if (capture.object_mask) slots.push_back({"mask", {core::source(capture.object_mask->value)}});
  const NodeHandle ev =
      b.add("evaluate", id, {{"mode", "truth"}, {"image_scale", pipeline.render.image_scale.value}},
            std::move(slots), loc);
  if (!to.empty()) b.publish(ev, "metrics", to);
  return ev;
}

std::optional<NodeHandle> add_truth_nodes(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                                          const manifest::CaptureManifest& capture,
                                          const std::string& e, const std::filesystem::path& envmap,
                                          const core::InputRef& relit,
                                          const std::optional<std::filesystem::path>& truth_scale,
                                          const std::optional<core::InputRef>& choice) {
  if (!capture.ground_truth) return std::nullopt;
  const std::string gt_loc = capture.ground_truth->loc.str();
  std::vector<Slot> slots = {{"scene", {core::source(capture.ground_truth->scene.value)}},
                             {"envmap", {core::source(envmap)}}};
  if (truth_scale) slots.push_back({"light_stage", {core::source(*truth_scale)}});
  json params = render_params(pipeline);
  params["rotations_deg"] = rotations_deg(pipeline);
  if (capture.light_stage && capture.light_stage->intensities) {
    slots.push_back({"intensities", {core::source(capture.light_stage->intensities->value)}});
    params["lights"] = static_cast<int>(capture.light_stage->images.size());
    const json integ = section(pipeline, "integrate");
    if (integ.contains("intensities")) params["intensities"] = integ["intensities"];
  }
  OutputChoice out;
  out.counts["frames"] = static_cast<int>(pipeline.render.rotations.value.size());
  const NodeHandle t = b.add("truth", "truth/" + e, params, std::move(slots), gt_loc, out);
  const std::string to = metrics_name(pipeline, "metrics", e);
  const NodeHandle ev = add_truth_evaluation(b, pipeline, capture, "evaluate/truth/" + e, relit,
                                             t.outs("frames"), gt_loc, choice ? "" : to);
  if (choice) {  // basis: auto: metrics.json also records every candidate's CV error
    const NodeHandle m = b.add("metrics_choice", "metrics/" + e, json::object(),
                               {{"metrics", {ev.out("metrics")}}, {"choice", {*choice}}}, gt_loc);
    b.publish(m, "merged", to);
  }
  return t;
}

}  // namespace relight::plan
