#include "plan/display.h"

#include "plan/common.h"

namespace relight::plan {

using nlohmann::json;

void add_display_nodes(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                       const manifest::CaptureManifest& capture, const std::string& e,
                       const std::string& loc, const core::InputRef& relit,
                       const core::InputRef& envmap) {
  core::InputRef shown = relit;
  const bool enabled = user_param(pipeline, "background", "enabled", true).get<bool>();
  if (capture.object_mask && enabled) {
    json bp = section(pipeline, "background");
    bp["image_scale"] = pipeline.render.image_scale.value;
    const NodeHandle bg =
        b.add("background", "background/" + e, bp,
              {{"relit", {shown}},
               {"envmap", {envmap}},
               {"mask", {core::source(capture.object_mask->value)}}},
              loc);
    shown = bg.out("frames");
  } else {
    plan.decisions["background"] = {
        {"value", false},
        {"reason",
         capture.object_mask ? "background.enabled is false" : "the capture has no object_mask"}};
  }
  const NodeHandle f = b.add("frames", "frames/" + e, frames_params(pipeline),
                             {{"frames", {shown}}}, loc);
  b.publish(f, "frames", "frames/" + e);
}

}  // namespace relight::plan
