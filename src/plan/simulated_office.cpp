// The simulated office room planner (thesis 6.2): a light-stage (dense) capture, plus the office
// capture named by stages.simulate.office, whose probes are the room's lighting conditions.
//
//   (a) the dense method: the light-stage graph of plan_light_stage, unchanged (node ids and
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
// The office method itself is plan_office_relighting (plan_office_room.h), the office
// pipeline's own block, planned into a graph of its own and merged under the office/ prefix;
// the probes and the subtraction before it are planned here because the office pipeline plans
// them from a capture's own object brackets, which a simulated capture does not have.
#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "base/error.h"
#include "plan/plan.h"
#include "plan/common.h"
#include "plan/office_room.h"
#include "stages/frames.h"
#include "stages/simulate.h"

namespace relight::plan {

Plan plan_light_stage(const manifest::PipelineManifest&, const manifest::CaptureManifest&,
                      const PlanInputs&);

namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;
using nlohmann::json;

bool is_float_image(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e == ".exr" || e == ".hdr" || e == ".pfm";
}

/// Integration params of the simulation: the light-stage pipeline's own (integrate section),
/// so each condition is relit exactly as the dense method relights an env map.
json simulate_params(const PipelineManifest& pipeline, const CaptureManifest& office) {
  json p = json::object();
  const json user = stage_params(pipeline, "integrate");
  std::string kind = user.value("kind", "point");
  if (kind == "gaussian") kind = "gaussian_angular";
  p["kind"] = kind;
  if (user.contains("sigma") && user["sigma"].is_number()) p["sigma_deg"] = user["sigma"];
  if (user.contains("variance")) p["variance"] = user["variance"];
  if (user.contains("intensities")) p["intensities"] = user["intensities"];
  json ids = json::array();
  for (const Condition& c : office.conditions) ids.push_back(c.id.value);
  p["conditions"] = ids;
  return p;
}

/// Each office condition's probe as a linear lat-long map: merged (brackets or one LDR
/// picture) and unwrapped (mirror ball) as the office pipeline does.
std::vector<core::InputRef> plan_probes(core::Graph& g, const PipelineManifest& pipeline,
                                        const CaptureManifest& office) {
  std::vector<core::InputRef> out;
  for (const Condition& c : office.conditions) {
    const manifest::Probe& pr = *c.probe;
    const std::string id = c.id.value;
    core::InputRef merged = core::source(pr.brackets.front().image.value);
    const bool single_hdr = pr.brackets.size() == 1 && is_float_image(pr.brackets[0].image.value);
    if (!single_hdr || pr.brackets.front().shutter || pr.brackets.front().stops) {
      // Exposures relative within the probe's brackets (aperture and ISO are one per
      // condition): a per-condition factor reaches the probe and its simulated image alike.
      json ex = json::array();
      for (const auto& b : pr.brackets) {
        double t = c.shutter ? c.shutter->value : 1.0;
        if (b.shutter) t = b.shutter->value;
        if (b.stops) t *= std::exp2(b.stops->value);
        ex.push_back(t);
      }
      json hp = {{"response", manifest::response_name(office.camera.response.value)},
                 {"gamma", office.camera.gamma.value},
                 {"smoothness", office.camera.smoothness.value},
                 {"exposures", ex}};
      if (pr.brackets.size() == 1 && office.camera.response.value == manifest::Response::calibrate)
        hp["response"] = "linear";
      core::Node h = stage_node("office/hdr_probe/" + id, "hdr_merge", hp, pr.loc.str());
      std::vector<core::InputRef> files;
      for (const auto& b : pr.brackets) files.push_back(core::source(b.image.value));
      h.inputs = {{"brackets", std::move(files)}};
      h.outputs = {"radiance.exr", "confidence.exr", "flags.exr", "hdr_merge.json"};
      g.add(std::move(h));
      merged = core::output_of("office/hdr_probe/" + id, "radiance.exr");
    }
    if (pr.format.value == manifest::ProbeFormat::mirror_ball) {
      json up = stage_params(pipeline, "probe_unwrap");
      up["circle"] = {pr.circle->value.cx, pr.circle->value.cy, pr.circle->value.r};
      core::Node u = stage_node("office/probe/" + id, "probe_unwrap", up, pr.loc.str());
      u.inputs = {{"ball", {merged}}};
      u.outputs = {"latlong.exr"};
      g.add(std::move(u));
      merged = core::output_of("office/probe/" + id, "latlong.exr");
    }
    out.push_back(merged);
  }
  return out;
}

/// One condition of the simulated capture: its image and probe as planned so far.
struct SimCondition {
  const Condition* c;
  core::InputRef object;
  core::InputRef probe;
};

/// Overlap (full - half window) and indirect-light (- dark room) removal on the simulated
/// images and the probes alike (thesis 5.4.3, 5.4.4), as plan_office_room does.
void plan_subtraction(core::Graph& g, const PipelineManifest& pipeline,
                      const CaptureManifest& office, std::vector<SimCondition>& conds) {
  const json sub_user = stage_params(pipeline, "subtract");
  const bool indirect = sub_user.value("indirect", true);
  const bool overlaps = sub_user.value("overlaps", true);
  const Condition* dark = office.dark_room();
  const std::vector<SimCondition> before = conds;
  auto find = [&](const std::string& cid) -> const SimCondition* {
    for (const SimCondition& p : before)
      if (p.c->id.value == cid) return &p;
    return nullptr;
  };
  for (SimCondition& pc : conds) {
    const SimCondition* minus = nullptr;
    if (overlaps && pc.c->overlap_of)
      minus = find(pc.c->overlap_of->value);
    else if (indirect && dark != nullptr && pc.c != dark)
      minus = find(dark->id.value);
    if (minus == nullptr) continue;
    const std::string id = "office/sub/" + pc.c->id.value;
    core::Node o = stage_node(id + "/object", "subtract", json::object(), pc.c->loc.str());
    o.inputs = {{"minuend", {pc.object}}, {"subtrahends", {minus->object}}};
    o.outputs = {"difference.exr", "subtract.json"};
    g.add(std::move(o));
    pc.object = core::output_of(id + "/object", "difference.exr");
    core::Node p = stage_node(id + "/probe", "subtract", json::object(), pc.c->loc.str());
    p.inputs = {{"minuend", {pc.probe}}, {"subtrahends", {minus->probe}}};
    p.outputs = {"difference.exr", "subtract.json"};
    g.add(std::move(p));
    pc.probe = core::output_of(id + "/probe", "difference.exr");
  }
}

/// Adds `sub`'s nodes to `into` with `prefix` before their ids (and before every reference to
/// them; references to other nodes are kept), its publications under `prefix` and its
/// decisions with keys prefixed `key_prefix`.
void merge_prefixed(Plan& into, const Plan& sub, const std::string& prefix,
                    const std::string& key_prefix) {
  std::set<std::string> ids;
  for (const core::Node& n : sub.graph.nodes()) ids.insert(n.id);
  for (core::Node n : sub.graph.nodes()) {
    n.id = prefix + n.id;
    for (core::InputSlot& slot : n.inputs)
      for (core::InputRef& r : slot.refs)
        if (auto* o = std::get_if<core::NodeOutputRef>(&r); o && ids.count(o->node))
          o->node = prefix + o->node;
    into.graph.add(std::move(n));
  }
  for (const core::Publication& p : sub.graph.publications())
    into.graph.publish(ids.count(p.from.node) ? prefix + p.from.node : p.from.node, p.from.output,
                       std::filesystem::path(prefix) / p.to);
  for (const auto& [k, v] : sub.decisions.items()) into.decisions[key_prefix + k] = v;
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

  // (a) The dense method, exactly as the light-stage pipeline plans it; its publications go
  // under dense/ so that metrics.json is the office-vs-dense comparison.
  Plan plan;
  {
    Plan dense = plan_light_stage(pipeline, capture, inputs);
    for (const core::Node& n : dense.graph.nodes()) plan.graph.add(n);
    for (const core::Publication& p : dense.graph.publications())
      plan.graph.publish(p.from.node, p.from.output, std::filesystem::path("dense") / p.to);
    plan.decisions = std::move(dense.decisions);
  }
  core::Graph& g = plan.graph;
  if (pipeline.render.normalise.value != manifest::Normalise::none)
    plan.decisions["render.normalise"] = {
        {"value", "max_channel_sum"},
        {"reason",
         "each method divides its frames by its own weights' largest channel sum, so "
         "metrics.json also measures the two normalisations' difference; use none for a "
         "radiometric comparison"}};

  // (b) The simulated office capture: the dense capture relit under every office probe.
  const std::vector<core::InputRef> probes = plan_probes(g, pipeline, office);
  const manifest::StageParams* sp = pipeline.stage("simulate");
  const std::string sim_loc = sp ? sp->loc.str() : pipeline.file.string();
  std::vector<SimCondition> conds;
  {
    core::Node s = stage_node("simulate", "simulate", simulate_params(pipeline, office), sim_loc);
    s.inputs = {{"stack", {core::output_of("stack", "stack.rla")}},
                {"lights", {core::output_of("directions", "directions.json")}},
                {"probes", probes}};
    if (const core::Node* st = g.find("stack"))  // a stack of the object's pixels only
      for (const std::string& o : st->outputs)
        if (o == "pixels.rla") s.inputs.push_back({"pixels", {core::output_of("stack", o)}});
    for (std::size_t k = 0; k < office.conditions.size(); ++k) {
      const std::string name = stages::simulated_image_name(static_cast<int>(k));
      s.outputs.push_back(name);
      conds.push_back({&office.conditions[k], core::output_of("simulate", name), probes[k]});
    }
    s.outputs.push_back("simulate.json");
    g.add(std::move(s));
    for (std::size_t k = 0; k < office.conditions.size(); ++k)
      g.publish("simulate", stages::simulated_image_name(static_cast<int>(k)),
                "simulated/" + office.conditions[k].id.value + ".exr");
    g.publish("simulate", "simulate.json", "simulated/simulate.json");
  }
  bool tinted = false;
  for (const Condition& c : office.conditions) tinted = tinted || c.tinted.value;
  if (tinted)
    plan.decisions["colour_scale"] = {
        {"value", false},
        {"reason",
         "the simulated capture has one white balance for every condition: tinted office "
         "conditions need no colour scaling"}};
  plan_subtraction(g, pipeline, office, conds);
  // The office method on the simulated capture, planned by the office pipeline's own block
  // (stack, lighting basis, optimise, relight, display) under office/. Its capture is the office
  // capture (conditions, manual lights, mask sets) seen through the dense capture's camera
  // (object mask); truth is compared below against the dense capture's truth frames.
  {
    OfficeRelightInputs in;
    for (std::size_t k = 0; k < conds.size(); ++k) {
      in.conditions.push_back(conds[k].c);
      in.objects.push_back(conds[k].object);
      in.probes.push_back(conds[k].probe);
      if (conds[k].c == office.dark_room()) in.dark_index = static_cast<int>(k);
    }
    CaptureManifest seen = office;
    seen.object_mask = capture.object_mask;
    seen.ground_truth.reset();
    Plan sub;
    plan_office_relighting(sub, pipeline, seen, in);
    merge_prefixed(plan, sub, "office/", "office.");
  }

  // (c) Office method vs dense method, frame by frame; both against truth when there is one.
  std::set<std::string> used;
  const bool one_env = pipeline.render.envmaps.size() == 1;
  for (const auto& env : pipeline.render.envmaps) {
    const std::string e = env_name(env.value, used);
    const std::string loc = env.loc.str();
    core::Node ev =
        stage_node("evaluate/office_vs_dense/" + e, "evaluate",
                   {{"mode", "truth"}, {"image_scale", pipeline.render.image_scale.value}}, loc);
    ev.inputs = {{"frames", {core::output_of("office/relight/" + e, "relit/")}},
                 {"truth", {core::output_of("relight/" + e, "relit/")}}};
    if (capture.object_mask)
      ev.inputs.push_back({"mask", {core::source(capture.object_mask->value)}});
    ev.outputs = {"metrics.json"};
    g.add(std::move(ev));
    g.publish("evaluate/office_vs_dense/" + e, "metrics.json",
              one_env ? "metrics.json" : "metrics_" + e + ".json");

    const core::Node* truth = g.find("truth/" + e);
    if (truth == nullptr) continue;
    std::vector<core::InputRef> truth_frames;
    for (const std::string& o : truth->outputs)
      truth_frames.push_back(core::output_of(truth->id, o));
    core::Node et =
        stage_node("evaluate/office_truth/" + e, "evaluate",
                   {{"mode", "truth"}, {"image_scale", pipeline.render.image_scale.value}},
                   capture.ground_truth->loc.str());
    et.inputs = {{"frames", {core::output_of("office/relight/" + e, "relit/")}},
                 {"truth", std::move(truth_frames)}};
    if (capture.object_mask)
      et.inputs.push_back({"mask", {core::source(capture.object_mask->value)}});
    et.outputs = {"metrics.json"};
    g.add(std::move(et));
    g.publish("evaluate/office_truth/" + e, "metrics.json",
              one_env ? "office/metrics.json" : "office/metrics_" + e + ".json");
  }
  return plan;
}

}  // namespace relight::plan
