// The simulated office room planner (thesis 6.2): a light-stage (dense) capture, plus the office
// capture named by stages.simulate.office, whose probes are the room's lighting conditions.
//
//   (a) the dense method: the light-stage graph of light_stage.cpp, unchanged (node ids and
//       params as in pipelines/light_stage.yaml, so both pipelines share cache entries), its
//       publications under dense/ (dense/frames/<env>, dense/metrics.json against truth);
//   (b) office/probe/<c> (each condition's probe as a linear lat-long map) ── simulate (the
//       dense capture relit under every probe: the simulated office capture, published as
//       simulated/<c>.exr) ── office/sub/<c>/{object,probe} (overlap and dark-room removal, as
//       the office pipeline does) ── office/stack, office/lights (when the basis is Voronoi),
//       office/cells/<env>, office/basis/<env>, office/optimise/<env>, office/relight/<env>,
//       office/background/<env>, office/frames/<env> (published under office/);
//   (c) evaluate/office_vs_dense/<env>: the office method's frames against the dense method's,
//       frame by frame within the object mask -> metrics.json; for captures with ground truth
//       also evaluate/office_truth/<env> (office/metrics.json) next to the dense method's
//       evaluate/truth/<env> (dense/metrics.json).
// The simulated capture has one white balance for every condition, so no colour scaling is
// planned (thesis 5.4.2 corrects a camera's, and the simulated images have none to correct).
// The office method itself is plan_office_relighting (office_relight.cpp), the office
// pipeline's own block, planned with the node-id prefix office/;
// the probes and the subtraction before it are planned here because the office pipeline plans
// them from a capture's own object brackets, which a simulated capture does not have.
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "plan/builder.h"
#include "plan/common.h"
#include "plan/office_blocks.h"
#include "plan/office_room.h"
#include "plan/plan.h"
#include "plan/stack.h"
#include "plan/truth.h"
#include "plan/voronoi_relight.h"

namespace relight::plan {

Plan plan_light_stage(const manifest::PipelineManifest&, const manifest::CaptureManifest&,
                      const PlanInputs&);

namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;
using nlohmann::json;

/// Exposures of a probe's brackets relative within the probe (aperture and ISO are one per
/// condition): a per-condition factor reaches the probe and its simulated image alike.
std::vector<double> probe_exposures(const Condition& c) {
  std::vector<double> ex;
  for (const auto& b : c.probe->brackets) {
    double t = c.shutter ? c.shutter->value : 1.0;
    if (b.shutter) t = b.shutter->value;
    if (b.stops) t *= std::exp2(b.stops->value);
    ex.push_back(t);
  }
  return ex;
}

/// The dense method, exactly as the light-stage pipeline plans it (so both pipelines share
/// cache entries); its publications go under dense/ so that metrics.json is the
/// office-vs-dense comparison.
Plan plan_dense(const PipelineManifest& pipeline, const CaptureManifest& capture,
                const PlanInputs& inputs) {
  Plan plan;
  Plan dense = plan_light_stage(pipeline, capture, inputs);
  for (const core::Node& n : dense.graph.nodes()) plan.graph.add(n);
  for (const core::Publication& p : dense.graph.publications())
    plan.graph.publish(p.from.node, p.from.output, std::filesystem::path("dense") / p.to);
  plan.decisions = std::move(dense.decisions);
  if (pipeline.render.normalise.value != manifest::Normalise::none)
    plan.decisions["render.normalise"] = {
        {"value", "max_channel_sum"},
        {"reason",
         "each method divides its frames by its own weights' largest channel sum, so "
         "metrics.json also measures the two normalisations' difference; use none for a "
         "radiometric comparison"}};
  return plan;
}

/// The simulated office capture: the dense capture relit under every office probe
/// (office/probe/<c>), published as simulated/<c>.exr. Returns each condition's images.
std::vector<ConditionImages> plan_simulation(NodeBuilder& b, Plan& plan,
                                             const PipelineManifest& pipeline,
                                             const CaptureManifest& office) {
  std::vector<core::InputRef> probes;
  for (const Condition& c : office.conditions)
    probes.push_back(add_probe(b, "office/", pipeline, false, office, c, probe_exposures(c), 1.0));
  json p = integrate_params(pipeline, "simulated-office");
  json ids = json::array();
  for (const Condition& c : office.conditions) ids.push_back(c.id.value);
  p["conditions"] = ids;
  const NodeHandle stack = b.node("stack");
  OutputChoice out;
  out.counts["images"] = static_cast<int>(office.conditions.size());
  const NodeHandle s = b.add("simulate", "simulate", p,
                             {{"stack", {stack.out("stack")}},
                              {"lights", {b.node("directions").out("directions")}},
                              {"probes", probes},
                              {"pixels", pixels_of(stack)}},
                             where(pipeline, "simulate"), out);
  std::vector<ConditionImages> conds;
  for (std::size_t k = 0; k < office.conditions.size(); ++k) {
    const int i = static_cast<int>(k);
    conds.push_back({&office.conditions[k], s.out("images", i), probes[k]});
    b.publish(s, "images", i, "simulated/" + office.conditions[k].id.value + ".exr");
  }
  b.publish(s, "report", "simulated/simulate.json");
  bool tinted = false;
  for (const Condition& c : office.conditions) tinted = tinted || c.tinted.value;
  if (tinted)
    plan.decisions["colour_scale"] = {
        {"value", false},
        {"reason",
         "the simulated capture has one white balance for every condition: tinted office "
         "conditions need no colour scaling"}};
  return conds;
}

/// The office method on the simulated capture, planned by the office pipeline's own block
/// (stack, lighting basis, optimise, relight, display) under office/. Its capture is the
/// office capture (conditions, manual lights, mask sets) seen through the dense capture's
/// camera (object mask); truth is compared against the dense capture's truth frames.
void plan_office_method(core::Graph& g, Plan& plan, const PipelineManifest& pipeline,
                        const CaptureManifest& capture, const CaptureManifest& office,
                        const std::vector<ConditionImages>& conds) {
  OfficeRelightInputs in;
  in.integrate_section = false;  // stages.integrate is the dense method's
  for (std::size_t k = 0; k < conds.size(); ++k) {
    in.conditions.push_back(conds[k].c);
    in.objects.push_back(conds[k].object);
    in.probes.push_back(*conds[k].probe);
    if (conds[k].c == office.dark_room()) in.dark_index = static_cast<int>(k);
  }
  CaptureManifest seen = office;
  seen.object_mask = capture.object_mask;
  seen.ground_truth.reset();
  Plan sub;  // for its decisions, recorded under office.
  NodeBuilder ob(g, "office/");
  plan_office_relighting(ob, sub, pipeline, seen, in);
  for (const auto& [k, v] : sub.decisions.items()) plan.decisions["office." + k] = v;
}

}  // namespace

Plan plan_simulated_office(const PipelineManifest& pipeline, const CaptureManifest& capture,
                           const PlanInputs& inputs) {
  if (!capture.light_stage)
    fail(
        "{}: a simulated_office pipeline needs the dense capture: a capture with a light_stage "
        "section, but {} has none (the office capture is named by stages.simulate.office)",
        pipeline.kind.loc.str(), capture.file.string());
  if (!inputs.office)
    fail("{}: stages.simulate.office: the office capture was not read before planning",
         pipeline.kind.loc.str());
  const CaptureManifest& office = *inputs.office;

  // (a) The dense method; (b) the simulated office capture, its subtraction and the office
  // method under office/.
  Plan plan = plan_dense(pipeline, capture, inputs);
  NodeBuilder b(plan.graph);
  std::vector<ConditionImages> conds = plan_simulation(b, plan, pipeline, office);
  add_subtraction(b, "office/", pipeline, office.dark_room(), conds);
  plan_office_method(plan.graph, plan, pipeline, capture, office, conds);

  // (c) Office method vs dense method, frame by frame; both against truth when there is one.
  std::set<std::string> used;
  for (const auto& env : pipeline.render.envmaps) {
    const std::string e = env_name(env.value, used);
    const core::InputRef office_relit = b.node("office/relight/" + e).out("relit");
    add_truth_evaluation(b, pipeline, capture, "evaluate/office_vs_dense/" + e, office_relit,
                         {b.node("relight/" + e).out("relit")}, env.loc.str(),
                         metrics_name(pipeline, "metrics", e));
    if (!b.has("truth/" + e)) continue;
    add_truth_evaluation(b, pipeline, capture, "evaluate/office_truth/" + e, office_relit,
                         b.node("truth/" + e).outs("frames"), capture.ground_truth->loc.str(),
                         "office/" + metrics_name(pipeline, "metrics", e));
  }
  return plan;
}

}  // namespace relight::plan
