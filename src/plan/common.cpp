#include "plan/common.h"

#include <fmt/format.h>

#include <cctype>
#include <vector>

#include "base/error.h"
#include "stages/frames.h"

namespace relight::plan {

using nlohmann::json;

json stage_params(const manifest::PipelineManifest& pipeline, const std::string& kind) {
  const manifest::StageParams* sp = pipeline.stage(kind);
  if (!sp || !sp->params.is_object()) return json::object();
  return sp->params;
}

std::string where(const manifest::PipelineManifest& pipeline, const std::string& kind) {
  const manifest::StageParams* sp = pipeline.stage(kind);
  return sp ? sp->loc.str() : pipeline.file.string();
}

std::string env_name(const std::filesystem::path& p, std::set<std::string>& used) {
  std::string base = p.stem().string();
  for (char& c : base)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  std::string name = base;
  for (int k = 2; used.count(name); ++k) name = fmt::format("{}_{}", base, k);
  used.insert(name);
  return name;
}

json integrate_params(const manifest::PipelineManifest& pipeline,
                      const std::string& pipeline_name) {
  json rotations = json::array();
  for (double a : pipeline.render.rotations.value) rotations.push_back(a);
  json integ = {{"rotations_deg", rotations}};
  const json p = stage_params(pipeline, "integrate");
  std::string kind = p.value("kind", "point");
  if (kind == "gaussian") kind = "gaussian_angular";
  integ["kind"] = kind;
  if (p.contains("sigma")) {
    if (!p["sigma"].is_number())
      fail(
          "{}: integrate.sigma must be a number of degrees for the {} pipeline (auto is for "
          "office rooms), found {}",
          where(pipeline, "integrate"), pipeline_name, p["sigma"].dump());
    integ["sigma_deg"] = p["sigma"];
  }
  if (p.contains("variance")) integ["variance"] = p["variance"];
  if (p.contains("intensities")) integ["intensities"] = p["intensities"];
  return integ;
}

json voronoi_params_of(const manifest::PipelineManifest& pipeline) {
  json v = json::object();
  if (pipeline.render.working_resolution) {
    v["width"] = pipeline.render.working_resolution->value[0];
    v["height"] = pipeline.render.working_resolution->value[1];
  }
  return v;
}

json relight_params(const manifest::PipelineManifest& pipeline) {
  return {
      {"normalise",
       pipeline.render.normalise.value == manifest::Normalise::none ? "none" : "max_channel_sum"},
      {"exposure_stops", pipeline.render.exposure_stops.value}};
}

json frames_params(const manifest::PipelineManifest& pipeline) {
  json p = {{"exr", pipeline.outputs.exr.value == manifest::ExrOutput::half ? "half" : "float"},
            {"png", pipeline.outputs.png.value},
            {"contact_sheet", pipeline.outputs.contact_sheet.value},
            {"video", pipeline.outputs.video.value == manifest::VideoOutput::yes  ? "yes"
                      : pipeline.outputs.video.value == manifest::VideoOutput::no ? "no"
                                                                                  : "auto"}};
  const json user = stage_params(pipeline, "frames");
  if (user.contains("fps")) p["fps"] = user["fps"];
  return p;
}

std::vector<core::InputRef> decide_compact_stack(Plan& plan,
                                                 const manifest::PipelineManifest& pipeline,
                                                 const manifest::CaptureManifest& capture) {
  const bool compact =
      capture.object_mask && stage_params(pipeline, "background").value("enabled", true);
  plan.decisions["stack_object_pixels_only"] = {
      {"value", compact},
      {"reason", compact ? "the capture has an object_mask and the background replaces the rest"
                 : capture.object_mask ? "background.enabled is false"
                                       : "the capture has no object_mask"}};
  std::vector<core::InputRef> pixels;
  if (compact) pixels.push_back(core::output_of("stack", "pixels.rla"));
  return pixels;
}

void add_display_nodes(Plan& plan, const manifest::PipelineManifest& pipeline,
                       const manifest::CaptureManifest& capture, const std::string& e,
                       const std::string& loc, const core::InputRef& envmap) {
  core::Graph& g = plan.graph;
  core::InputRef shown = core::output_of("relight/" + e, "relit/");
  const json bg = stage_params(pipeline, "background");
  const bool background = capture.object_mask && bg.value("enabled", true);
  if (background) {
    json bp = {{"image_scale", pipeline.render.image_scale.value}};
    if (bg.contains("fov_deg")) bp["fov_deg"] = bg["fov_deg"];
    core::Node b = stage_node("background/" + e, "background", bp, loc);
    b.inputs = {{"relit", {shown}},
                {"envmap", {envmap}},
                {"mask", {core::source(capture.object_mask->value)}}};
    b.outputs = {"frames/"};
    g.add(std::move(b));
    shown = core::output_of("background/" + e, "frames/");
  } else {
    plan.decisions["background"] = {
        {"value", false},
        {"reason",
         capture.object_mask ? "background.enabled is false" : "the capture has no object_mask"}};
  }
  core::Node f = stage_node("frames/" + e, "frames", frames_params(pipeline), loc);
  f.inputs = {{"frames", {shown}}};
  f.outputs = {"frames/"};
  g.add(std::move(f));
  g.publish("frames/" + e, "frames/", "frames/" + e);
}

void add_truth_nodes(Plan& plan, const manifest::PipelineManifest& pipeline,
                     const manifest::CaptureManifest& capture, const std::string& e,
                     const core::InputRef& envmap, const std::string& weights_node,
                     const std::optional<std::filesystem::path>& scale_file) {
  if (!capture.ground_truth) return;
  core::Graph& g = plan.graph;
  const std::filesystem::path& scene = capture.ground_truth->scene.value;
  const std::string gt_loc = capture.ground_truth->loc.str();
  core::Node t = stage_node("truth/" + e, "truth", relight_params(pipeline), gt_loc);
  t.inputs = {{"scene", {core::source(scene)}},
              {"envmap", {envmap}},
              {"weights", {core::output_of(weights_node, "weights.rla")}},
              {"angles", {core::output_of(weights_node, "weights.json")}}};
  if (scale_file) t.inputs.push_back({"light_stage", {core::source(*scale_file)}});
  std::vector<core::InputRef> truth_frames;
  const int count = static_cast<int>(pipeline.render.rotations.value.size());
  for (int k = 0; k < count; ++k) {
    const std::string name = "truth_" + stages::frame_file_name(k, ".exr");
    t.outputs.push_back(name);
    truth_frames.push_back(core::output_of("truth/" + e, name));
  }
  g.add(std::move(t));
  core::Node ev =
      stage_node("evaluate/truth/" + e, "evaluate",
                 {{"mode", "truth"}, {"image_scale", pipeline.render.image_scale.value}}, gt_loc);
  ev.inputs = {{"frames", {core::output_of("relight/" + e, "relit/")}},
               {"truth", std::move(truth_frames)}};
  if (capture.object_mask)
    ev.inputs.push_back({"mask", {core::source(capture.object_mask->value)}});
  ev.outputs = {"metrics.json"};
  g.add(std::move(ev));
  g.publish("evaluate/truth/" + e, "metrics.json",
            pipeline.render.envmaps.size() == 1 ? "metrics.json" : "metrics_" + e + ".json");
}

void add_voronoi_relighting(Plan& plan, const manifest::PipelineManifest& pipeline,
                            const manifest::CaptureManifest& capture,
                            const std::string& pipeline_name,
                            const std::vector<core::InputRef>& pixels,
                            const std::optional<std::filesystem::path>& scale_file) {
  core::Graph& g = plan.graph;
  const json integ = integrate_params(pipeline, pipeline_name);
  const json voronoi = voronoi_params_of(pipeline);
  const json relight = relight_params(pipeline);
  if (pipeline.render.envmaps.empty())
    fail("{}: render.envmaps is empty: give at least one lat-long env map",
         pipeline.render.loc.str());
  std::set<std::string> used;
  for (const auto& env : pipeline.render.envmaps) {
    const std::string e = env_name(env.value, used);
    const std::string loc = env.loc.str();
    core::Node cells = stage_node("cells/" + e, "voronoi", voronoi, loc);
    cells.inputs = {{"lights", {core::output_of("directions", "directions.json")}},
                    {"envmap", {core::source(env.value)}}};
    cells.outputs = {"cells.rla", "envmap.exr", "cells.png"};
    g.add(std::move(cells));

    core::Node w = stage_node("weights/" + e, "integrate", integ, where(pipeline, "integrate"));
    w.inputs = {{"lights", {core::output_of("directions", "directions.json")}},
                {"cells", {core::output_of("cells/" + e, "cells.rla")}},
                {"envmap", {core::output_of("cells/" + e, "envmap.exr")}}};
    w.outputs = {"weights.rla", "weights.json"};
    g.add(std::move(w));

    core::Node r = stage_node("relight/" + e, "relight", relight, loc);
    r.inputs = {{"stack", {core::output_of("stack", "stack.rla")}},
                {"weights", {core::output_of("weights/" + e, "weights.rla")}},
                {"angles", {core::output_of("weights/" + e, "weights.json")}}};
    if (!pixels.empty()) r.inputs.push_back({"pixels", pixels});
    r.outputs = {"relit/"};
    g.add(std::move(r));

    add_display_nodes(plan, pipeline, capture, e, loc, core::output_of("cells/" + e, "envmap.exr"));
    g.publish("cells/" + e, "cells.png", "cells/" + e + ".png");
    add_truth_nodes(plan, pipeline, capture, e, core::output_of("cells/" + e, "envmap.exr"),
                    "weights/" + e, scale_file);
  }
}

}  // namespace relight::plan
