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
      fail(
          "{}: integrate.sigma must be a number of degrees for the {} pipeline, found {}",
          where(pipeline, "integrate"), pipeline_name, sigma.dump());
  }
  return p;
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
    const NodeHandle cells =
        b.add("voronoi", "cells/" + e, working_resolution(pipeline),
              {{"lights", {directions.out("directions")}}, {"envmap", {core::source(env.value)}}},
              loc);
    const NodeHandle w = b.add("integrate", "weights/" + e, integ,
                               {{"lights", {directions.out("directions")}},
                                {"cells", {cells.out("cells")}},
                                {"envmap", {cells.out("envmap")}}},
                               where(pipeline, "integrate"));
    const std::vector<Slot> relight = {{"stack", {stack.out("stack")}},
                                       {"weights", {w.out("weights")}},
                                       {"angles", {w.out("angles")}},
                                       {"pixels", pixels_of(stack)}};
    add_display_nodes(b, plan, pipeline, capture, e, loc, relight, cells.out("envmap"));
    b.publish(cells, "preview", "cells/" + e + ".png");
    if (object_frames_wanted(pipeline, capture)) {
      const NodeHandle r = b.add("relight", "relight/" + e, relight_params(pipeline), relight, loc);
      add_truth_nodes(b, pipeline, capture, e, env.value, r.out("relit"), truth_scale);
    }
  }
}

}  // namespace relight::plan
