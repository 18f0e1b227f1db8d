// The office-room planner (thesis chapter 5): turns an office-room capture and an office_room
// pipeline into the stage graph
//
//   hdr/<c> ──┬─ sub/<c>/object ─┬─ colour/<c> (tinted) ─┬─ stack ── relight/<env> ─
//   probe/<c> ┘ (merge, unwrap)  └─ sub/<c>/probe ───────┴─ lights ── cells/<env> ─┐       │
//                                                      └──────────── basis/<env> ── optimise/<env>
//
// plus, for synthetic captures with ground_truth, truth/<env> (the analytic scene times synth's
// recorded radiance -> merged-image scale, truth/office_room.json's linear_scale) and
// evaluate/truth/<env> (-> metrics.json). Everything after subtraction is
// plan_office_relighting (office_relight.cpp), for planners that reuse the office method.
// Weights are in probe units by default (lighting_basis.units): each mask's env-map energy
// over the condition's own probe energy in it, so relit frames are in the capture's radiance
// units and comparable with ground truth; `units: envmap` is eq. 5.9 as the thesis wrote it.
// Only what the capture needs is planned ("model only what a scene requires"): no colour node
// without a tinted condition, no subtraction without a dark room or an overlap, no relighting
// without probes and env maps (a capture of brackets alone, like captures/memorial_debevec,
// just merges and publishes hdr/<c>.exr), no optimise node unless the pipeline lists it.
// Exposures: every bracket's relative exposure t (ISO/100) / N^2 is divided by the reference
// condition's, so merged object radiances are in the reference picture's units (thesis 5.4.1;
// this is what makes a Program-mode capture consistent). Probe brackets are merged in scene
// radiance units (math::scene_radiance_exposure), the units of a probe given as one HDR image
// and of the env map, so relit frames are the reference picture of the object in the map.
// Aperture and ISO the manifest leaves out are read from the first bracket's EXIF block (a
// bracket's missing shutter is filled from its EXIF exposure time by the manifest loader); a
// disagreement is a warning and the manifest wins.
#include "plan/office_room.h"

#include <string>
#include <vector>

#include "base/error.h"
#include "math/exposure.h"
#include "plan/builder.h"
#include "plan/common.h"
#include "plan/exposure.h"
#include "plan/hdr.h"
#include "plan/office_blocks.h"
#include "plan/plan.h"

namespace relight::plan {
namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;
using nlohmann::json;

/// The colour patch stages.colour_scale.patch names (the first one by default).
const manifest::ColourPatch& colour_patch(const PipelineManifest& pipeline,
                                          const CaptureManifest& capture,
                                          const ConditionImages& pc) {
  if (capture.colour_patches.empty())
    fail(
        "{}: condition '{}' is tinted but the capture has no colour_patches to derive its "
        "colour scaling from",
        pc.c->tinted.loc.str(), pc.c->id.value);
  const manifest::StageParams* sp = pipeline.stage("colour_scale");
  if (sp == nullptr || !sp->params.contains("patch")) return capture.colour_patches.front();
  const std::string name = sp->params["patch"].get<std::string>();
  for (const auto& cp : capture.colour_patches)
    if (cp.name.value == name) return cp;
  fail("{}: colour_scale.patch '{}' is not a colour patch of {}", sp->where("patch").str(), name,
       capture.file.string());
}

/// Colour scaling of tinted conditions from the wall patch (5.4.2): `reference` and each
/// condition's object are the subtracted images (direct light only), so the factors compare the
/// tinted light with the reference's, not with the dark room's indirect light in both.
void add_colour_scaling(NodeBuilder& b, const PipelineManifest& pipeline,
                        const CaptureManifest& capture, const core::InputRef& reference,
                        const std::vector<ConditionImages>& before,
                        std::vector<ConditionImages>& conds) {
  const json statistic = user_param(pipeline, "colour_scale", "statistic", "mean");
  if (statistic != "mean")
    fail("{}: colour_scale.statistic '{}' is not supported; the patch mean (eq. 5.1-5.3) is",
         where(pipeline, "colour_scale"), statistic.get<std::string>());
  for (std::size_t k = 0; k < conds.size(); ++k) {
    ConditionImages& pc = conds[k];
    if (!pc.c->tinted.value) continue;
    const auto& r = colour_patch(pipeline, capture, pc).rect.value;
    json p = section(pipeline, "colour_scale");
    p["rect"] = {r.x, r.y, r.w, r.h};
    std::vector<core::InputRef> targets = {pc.object};
    if (pc.probe) targets.push_back(*pc.probe);
    OutputChoice out;
    out.counts["scaled"] = static_cast<int>(targets.size());
    const NodeHandle n = b.add(
        "colour_scale", "colour/" + pc.c->id.value, p,
        {{"tinted", {pc.object}},
         {"reference", {reference}},
         {"targets", targets},
         {"tinted_before", {before[k].object}}},
        pc.c->tinted.loc.str(), out);
    pc.object = n.out("scaled", 0);
    if (pc.probe) pc.probe = n.out("scaled", 1);
  }
}

}  // namespace

Plan plan_office_room(const PipelineManifest& pipeline, const CaptureManifest& capture,
                      const PlanInputs& inputs) {
  if (capture.conditions.empty())
    fail("{}: an office_room pipeline needs a capture with conditions, but {} has none",
         pipeline.kind.loc.str(), capture.file.string());
  Plan plan;
  NodeBuilder b(plan.graph);
  const Condition* ref = capture.reference();
  if (ref == nullptr) fail("{}: the capture has no reference condition", capture.file.string());
  const Condition* dark = capture.dark_room();
  const auto ref_settings = condition_settings(*ref, inputs, plan.decisions);
  const double ref_exposure = bracket_exposures(ref->brackets, *ref, ref_settings, inputs).front();

  // 1. HDR of the object and the probe of every condition, in reference units.
  std::vector<ConditionImages> conds;
  std::optional<core::InputRef> ref_radiance;
  bool any_probe = false;
  for (const Condition& c : capture.conditions) {
    const auto s = condition_settings(c, inputs, plan.decisions);
    const std::string id = c.id.value;
    std::optional<std::filesystem::path> valid;
    if (capture.invalid_pixels.mask) valid = capture.invalid_pixels.mask->value;
    const NodeHandle h = add_hdr_merge(
        b, "hdr/" + id,
        hdr_params(&pipeline, capture,
                          bracket_exposures(c.brackets, c, s, inputs, &plan.decisions),
                          ref_exposure, &c),
        c.brackets, valid, c.loc.str());
    b.publish(h, "radiance", "hdr/" + id + ".exr");
    b.publish(h, "confidence", "hdr/" + id + ".confidence.exr");
    b.publish(h, "report", "hdr/" + id + ".json");
    if (&c == ref) ref_radiance = h.out("radiance");
    ConditionImages pc{&c, h.out("radiance"), std::nullopt};
    if (c.probe) {
      any_probe = true;
      // Probes in scene radiance units, the units of an HDR probe and of the env map (the
      // object stays in the reference picture's): lighting_basis divides the map by them.
      pc.probe = add_probe(b, "", pipeline, true, capture, c,
                           bracket_exposures(c.probe->brackets, c, s, inputs),
                           math::scene_radiance_exposure());
    }
    conds.push_back(pc);
  }

  // 2. Overlap and indirect-light removal; 3. colour scaling of tinted conditions after it,
  // measured on the subtracted images: alpha (T - D) scales only the tinted light, where
  // alpha (T) - D would leak (alpha - 1) D of indirect light into the condition (issue 14).
  const std::vector<ConditionImages> merged = conds;
  add_subtraction(b, "", pipeline, dark, conds);
  for (const ConditionImages& pc : conds)
    if (pc.c == ref) ref_radiance = pc.object;
  add_colour_scaling(b, pipeline, capture, *ref_radiance, merged, conds);

  if (!any_probe || pipeline.render.envmaps.empty()) {
    plan.decisions["relight"] = {
        {"value", false},
        {"reason", any_probe ? "render.envmaps is empty" : "the capture has no light probes"}};
    return plan;
  }
  OfficeRelightInputs in;
  for (const ConditionImages& pc : conds) {
    if (!pc.probe)
      fail("{}: condition '{}' has no probe; relighting needs every condition's probe",
           pc.c->loc.str(), pc.c->id.value);
    in.conditions.push_back(pc.c);
    in.objects.push_back(pc.object);
    in.probes.push_back(*pc.probe);
    if (pc.c == dark) in.dark_index = static_cast<int>(in.conditions.size()) - 1;
  }
  // The image scale applies to the merged, scaled and subtracted object radiance (linear), in
  // the stack: HDR merge, colour patches and subtraction stay at capture resolution.
  in.image_scale = pipeline.render.image_scale.value;
  in.truth_scale = inputs.truth_scale;
  plan_office_relighting(b, plan, pipeline, capture, in);
  return plan;
}

}  // namespace relight::plan
