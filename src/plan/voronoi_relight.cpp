#include "plan/voronoi_relight.h"

#include <set>

#include "base/error.h"
#include "plan/common.h"
#include "plan/display.h"
#include "plan/stack.h"
#include "plan/truth.h"

namespace relight::plan {

using nlohmann::json;

json integrate_params(const manifest::PipelineManifest& pipeline,
                      const std::string& pipeline_name) {
  json p = section(pipeline, "integrate");
  std::string kind = user_param(pipeline, "integrate", "kind").get<std::string>();
  if (kind == "gaussian") kind = "gaussian_angular";
  p["kind"] = kind;
  const json sigma = user_param(pipeline, "integrate", "sigma", nullptr);
  if (!sigma.is_null()) {
    if (!sigma.is_number())
      fail("{}: integrate.sigma must be a number of degrees for the {} pipeline, found {}",
           where(pipeline, "integrate"), pipeline_name, sigma.dump());
  }
  return p;
}

VoronoiEnvNodes add_voronoi_env_nodes(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                                      const json& integ, const std::filesystem::path& envmap,
                                      const std::string& e, const std::string& loc,
                                      const NodeHandle& directions, const NodeHandle& stack,
                                      bool relight) {
  const NodeHandle cells =
      b.add("voronoi", "cells/" + e, working_resolution(pipeline),
            {{"lights", {directions.out("directions")}}, {"envmap", {core::source(envmap)}}}, loc);
  const NodeHandle w = b.add("integrate", "weights/" + e, integ,
                             {{"lights", {directions.out("directions")}},
                              {"cells", {cells.out("cells")}},
                              {"envmap", {cells.out("envmap")}}},
                             where(pipeline, "integrate"));
  std::optional<NodeHandle> r;
  if (relight)
    r = b.add("relight", "relight/" + e, relight_params(pipeline),
              {{"stack", {stack.out("stack")}},
               {"weights", {w.out("weights")}},
               {"angles", {w.out("angles")}},
               {"pixels", pixels_of(stack)}},
              loc);
  return {cells, w, r};
}

void add_voronoi_relighting(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                            const manifest::CaptureManifest& capture,
                            const std::string& pipeline_name, const NodeHandle& directions,
                            const NodeHandle& stack,
                            const std::optional<std::filesystem::path>& truth_scale) {
  json integ = integrate_params(pipeline, pipeline_name);
  integ["rotations_deg"] = rotations_deg(pipeline);
  if (pipeline.render.envmaps.empty())
    fail("{}: render.envmaps is empty: give at least one lat-long env map",
         pipeline.render.loc.str());
  std::set<std::string> used;
  for (const auto& env : pipeline.render.envmaps) {
    const std::string e = env_name(env.value, used);
    const std::string loc = env.loc.str();
    const bool object_frames = object_frames_wanted(pipeline, capture);
    const VoronoiEnvNodes v = add_voronoi_env_nodes(b, pipeline, integ, env.value, e, loc,
                                                    directions, stack, object_frames);
    const std::vector<Slot> relight = {{"stack", {stack.out("stack")}},
                                       {"weights", {v.weights.out("weights")}},
                                       {"angles", {v.weights.out("angles")}},
                                       {"pixels", pixels_of(stack)}};
    add_display_nodes(b, plan, pipeline, capture, e, loc, relight, v.cells.out("envmap"));
    b.publish(v.cells, "preview", "cells/" + e + ".png");
    if (v.relit)
      add_truth_nodes(b, pipeline, capture, e, env.value, v.relit->out("relit"), truth_scale);
  }
}

}  // namespace relight::plan
