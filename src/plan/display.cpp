#include "plan/display.h"

#include "io/image_io.h"
#include "math/resize.h"
#include "plan/common.h"

namespace relight::plan {

using nlohmann::json;

void add_display_nodes(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                       const manifest::CaptureManifest& capture, const std::string& e,
                       const std::string& loc, const std::vector<Slot>& relight,
                       const core::InputRef& envmap) {
  json fp = frames_params(pipeline);
  const json render = render_params(pipeline);
  for (const auto& [k, v] : render.items()) fp[k] = v;
  fp["image_scale"] = pipeline.render.image_scale.value;
  std::vector<Slot> slots = relight;
  const bool enabled = user_param(pipeline, "background", "enabled", true).get<bool>();
  if (capture.object_mask && enabled) {
    const io::ImageInfo mask = io::read_image_info(capture.object_mask->value);
    const double scale = pipeline.render.image_scale.value;
    json bp = section(pipeline, "background");
    bp["width"] = math::scaled_extent(mask.width, scale);
    bp["height"] = math::scaled_extent(mask.height, scale);
    const NodeHandle bg = b.add("background", "background/" + e, bp, {{"envmap", {envmap}}}, loc);
    slots.push_back({"envmap", {envmap}});
    slots.push_back({"background", {bg.out("table")}});
    slots.push_back({"mask", {core::source(capture.object_mask->value)}});
  } else {
    plan.decisions["background"] = {
        {"value", false},
        {"reason",
         capture.object_mask ? "background.enabled is false" : "the capture has no object_mask"}};
  }
  const NodeHandle f = b.add("frames", "frames/" + e, fp, std::move(slots), loc);
  b.publish(f, "frames", "frames/" + e);
}

bool object_frames_wanted(const manifest::PipelineManifest& pipeline,
                          const manifest::CaptureManifest& capture) {
  // A simulated office room compares the office method's object frames with the dense
  // method's, frame by frame: both need them.
  return capture.ground_truth.has_value() ||
         pipeline.kind.value == manifest::PipelineKind::simulated_office ||
         user_param(pipeline, "relight", "object_frames", false).get<bool>();
}

}  // namespace relight::plan
