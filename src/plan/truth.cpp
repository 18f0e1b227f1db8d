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
  b.publish(ev, "metrics", to);
  return ev;
}

std::optional<NodeHandle> add_truth_nodes(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                                          const manifest::CaptureManifest& capture,
                                          const std::string& e, const core::InputRef& envmap,
                                          const NodeHandle& weights, const core::InputRef& relit,
                                          const std::optional<std::filesystem::path>& truth_scale) {
  if (!capture.ground_truth) return std::nullopt;
  const std::string gt_loc = capture.ground_truth->loc.str();
  std::vector<Slot> slots = {{"scene", {core::source(capture.ground_truth->scene.value)}},
                             {"envmap", {envmap}},
                             {"weights", {weights.out("weights")}},
                             {"angles", {weights.out("angles")}}};
  if (truth_scale) slots.push_back({"light_stage", {core::source(*truth_scale)}});
  OutputChoice out;
  out.counts["frames"] = static_cast<int>(pipeline.render.rotations.value.size());
  const NodeHandle t =
      b.add("truth", "truth/" + e, render_params(pipeline), std::move(slots), gt_loc, out);
  add_truth_evaluation(b, pipeline, capture, "evaluate/truth/" + e, relit, t.outs("frames"),
                       gt_loc, metrics_name(pipeline, "metrics", e));
  return t;
}

}  // namespace relight::plan
