#include "plan/stack.h"

#include "plan/common.h"

namespace relight::plan {

using nlohmann::json;

bool decide_compact_stack(Plan& plan, const manifest::PipelineManifest& pipeline,
                          const manifest::CaptureManifest& capture) {
  const bool background = user_param(pipeline, "background", "enabled", true).get<bool>();
  const bool compact = capture.object_mask && background;
  plan.decisions["stack_object_pixels_only"] = {
      {"value", compact},
      {"reason", compact ? "the capture has an object_mask and the background replaces the rest"
                 : capture.object_mask ? "background.enabled is false"
                                       : "the capture has no object_mask"}};
  return compact;
}

NodeHandle add_stack(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                     const manifest::CaptureManifest& capture, json params,
                     std::vector<core::InputRef> images, bool compact, std::string loc) {
  json p = section(pipeline, "stack");
  for (const auto& [k, v] : params.items()) p[k] = v;
  std::vector<Slot> slots = {{"images", std::move(images)}};
  OutputChoice out;
  if (compact) {
    slots.push_back({"mask", {core::source(capture.object_mask->value)}});
    out.optional = {"pixels"};
  }
  return b.add("stack", "stack", std::move(p), std::move(slots), std::move(loc), out);
}

std::vector<core::InputRef> pixels_of(const NodeHandle& stack) {
  if (!stack.has("pixels")) return {};
  return {stack.out("pixels")};
}

}  // namespace relight::plan
