#include "plan/basis_relight.h"

#include <set>
#include <vector>

#include "base/error.h"
#include "plan/common.h"
#include "plan/display.h"
#include "plan/stack.h"
#include "plan/truth.h"
#include "plan/voronoi_relight.h"

namespace relight::plan {

using nlohmann::json;

namespace {

/// One fit node to add: its stage kind, node id and params.
struct FitSpec {
  std::string kind;
  std::string id;
  json params;
};

std::vector<FitSpec> fit_specs(const manifest::PipelineManifest& pipeline,
                               const std::string& kind) {
  auto param = [&](const char* key) { return user_param(pipeline, "basis", key); };
  const bool skip = kind == "auto";
  std::vector<FitSpec> out;
  if (kind == "auto" || kind == "lambertian")
    out.push_back({"fit_lambertian",
                   "fit/lambertian",
                   {{"lambda", param("lambda")},
                    {"drop_dark", param("drop_dark")},
                    {"drop_bright", param("drop_bright")},
                    {"skip_degenerate", skip}}});
  if (kind == "auto" || kind == "ptm")
    out.push_back({"fit_ptm", "fit/ptm", {{"lambda", param("lambda")}, {"skip_degenerate", skip}}});
  if (kind == "auto") {
    for (int order = 1; order <= 3; ++order)
      out.push_back({"fit_hsh",
                     "fit/hsh" + std::to_string(order),
                     {{"lambda", param("lambda")}, {"order", order}, {"skip_degenerate", true}}});
  } else if (kind == "hsh") {
    const int order = param("order").get<int>();
    out.push_back({"fit_hsh",
                   "fit/hsh" + std::to_string(order),
                   {{"lambda", param("lambda")}, {"order", order}, {"skip_degenerate", false}}});
  }
  if (kind == "auto" || kind == "rbf")
    out.push_back({"fit_rbf",
                   "fit/rbf",
                   {{"lambda", param("lambda")},
                    {"rbf_sigma_deg", param("rbf_sigma_deg")},
                    {"skip_degenerate", skip}}});
  return out;
}

}  // namespace

void add_relighting(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                    const manifest::CaptureManifest& capture, const std::string& pipeline_name,
                    const NodeHandle& directions, const NodeHandle& stack,
                    const std::optional<std::filesystem::path>& truth_scale) {
  const std::string kind = user_param(pipeline, "basis", "kind").get<std::string>();
  if (kind == "voronoi") {
    add_voronoi_relighting(b, plan, pipeline, capture, pipeline_name, directions, stack,
                           truth_scale);
    return;
  }
  if (pipeline.render.envmaps.empty())
    fail("{}: render.envmaps is empty: give at least one lat-long env map",
         pipeline.render.loc.str());
  const std::string loc = where(pipeline, "basis");
  const std::vector<Slot> fit_slots = {{"stack", {stack.out("stack")}},
                                       {"pixels", pixels_of(stack)},
                                       {"lights", {directions.out("directions")}}};
  std::vector<core::InputRef> bases, coefficients;
  for (const FitSpec& f : fit_specs(pipeline, kind)) {
    const NodeHandle n = b.add(f.kind, f.id, f.params, fit_slots, loc);
    bases.push_back(n.out("basis"));
    coefficients.push_back(n.out("coefficients"));
  }
  std::optional<NodeHandle> choice;
  if (kind == "auto") {
    choice = b.add("basis", "basis/choice", section(pipeline, "basis"), fit_slots, loc);
    b.publish(*choice, "choice", "basis_choice.json");
    plan.decisions["basis"] = {
        {"value", "auto"},
        {"reason",
         "cross-validation on the capture picks the model at run time (node basis/choice): "
         "every candidate's error is in basis_choice.json, run.json's basis_choice, "
         "metrics.json (synthetic captures) and the report"},
        {"record", "basis_choice.json"}};
  } else {
    plan.decisions["basis"] = {{"value", kind}, {"reason", "stages.basis.kind"}};
  }
  json integ = integrate_params(pipeline, pipeline_name);
  integ["rotations_deg"] = rotations_deg(pipeline);
  json rp = render_params(pipeline);
  rp["outside"] = user_param(pipeline, "basis", "outside");
  std::set<std::string> used;
  for (const auto& env : pipeline.render.envmaps) {
    const std::string e = env_name(env.value, used);
    const std::string eloc = env.loc.str();
    const VoronoiEnvNodes v = add_voronoi_env_nodes(b, pipeline, integ, env.value, e, eloc,
                                                    directions, stack, kind == "auto");
    std::vector<Slot> slots = {{"bases", bases},
                               {"coefficients", coefficients},
                               {"pixels", pixels_of(stack)},
                               {"lights", {directions.out("directions")}},
                               {"envmap", {v.cells.out("envmap")}},
                               {"angles", {v.weights.out("angles")}}};
    if (choice) {
      slots.push_back({"choice", {choice->out("choice")}});
      slots.push_back({"voronoi", {v.relit->out("relit")}});
    }
    const NodeHandle r = b.add("relight_basis", "relight_basis/" + e, rp, std::move(slots), loc);
    b.publish(r, "used", metrics_name(pipeline, "basis_used", e));
    add_display_nodes(b, plan, pipeline, capture, e, eloc, {{"relit", {r.out("relit")}}},
                      v.cells.out("envmap"));
    add_truth_nodes(b, pipeline, capture, e, env.value, r.out("relit"), truth_scale,
                    choice ? std::optional(choice->out("choice")) : std::nullopt);
  }
}

}  // namespace relight::plan
