// The office method after HDR, scaling and subtraction (plan_office_relighting, office_room.h):
// the stack of the processed object images, the lighting basis per env map (mask sets, or
// Voronoi cells of the directions find_lights finds in the probes), optimise when the pipeline
// lists it, relight, display and truth. Shared by the office-room and simulated-office
// planners.
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "math/probe.h"
#include "math/sphere.h"
#include "plan/builder.h"
#include "plan/common.h"
#include "plan/display.h"
#include "plan/office_room.h"
#include "plan/truth.h"
#include "stages/highlight_direction.h"

namespace relight::plan {
namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;
using nlohmann::json;

/// A manual light clicked on condition `cond`'s mirror ball, as the theta/phi it shows (the
/// unwrap's own mapping), recorded in the plan's decisions.
json ball_pixel_light(Plan& plan, const Condition& cond, const manifest::LightSelection& l) {
  const manifest::Probe* pr = cond.probe ? &*cond.probe : nullptr;
  if (pr == nullptr || pr->format.value != manifest::ProbeFormat::mirror_ball || !pr->circle)
    fail(
        "{}: condition '{}': lights[].ball_pixel is a pixel of the mirror-ball probe "
        "image, but the condition's probe is not a mirror ball with a circle; give "
        "theta/phi, or pixel/rect on the lat-long probe",
        l.loc.str(), cond.id.value);
  const auto& cc = pr->circle->value;
  const math::Circle circle{cc.cx, cc.cy, cc.r};
  const math::DiskPoint dp = math::disk_from_image_coord(circle, l.pixel[0] + 0.5, l.pixel[1] + 0.5);
  if (dp.a * dp.a + dp.b * dp.b > 1.0)
    fail(
        "{}: condition '{}': lights[].ball_pixel [{}, {}] lies outside the ball's "
        "circle [{}, {}, {}] (pixel centres at integer coordinates)",
        l.loc.str(), cond.id.value, l.pixel[0], l.pixel[1], cc.cx, cc.cy, cc.r);
  const math::SphericalAngles a = math::angles_from_direction(
      stages::direction_from_ball_pixel(circle, l.pixel[0], l.pixel[1]));
  plan.decisions["find_lights." + cond.id.value + ".ball_pixel"].push_back(
      {{"ball_pixel", {l.pixel[0], l.pixel[1]}},
       {"theta_deg", a.theta * 180.0 / math::kPi},
       {"phi_deg", a.phi * 180.0 / math::kPi}});
  return {{"theta", a.theta}, {"phi", a.phi}};
}

/// Node "lights" (find_lights): the light directions of every condition's probe, manual
/// lights where the capture gives them, by `method` (or by `direction` for masks/energy).
NodeHandle add_find_lights(NodeBuilder& b, Plan& plan, const PipelineManifest& pipeline,
                           const OfficeRelightInputs& in, const std::string& method,
                           const std::string& direction) {
  json conditions = json::array();
  for (const Condition* cond : in.conditions) {
    json lights = json::array();
    for (const auto& l : cond->lights) {
      using K = manifest::LightSelection::Kind;
      if (l.kind == K::direction) lights.push_back({{"theta", l.theta}, {"phi", l.phi}});
      if (l.kind == K::pixel) lights.push_back({{"pixel", {l.pixel[0], l.pixel[1]}}});
      if (l.kind == K::rect) lights.push_back({{"rect", {l.rect.x, l.rect.y, l.rect.w, l.rect.h}}});
      if (l.kind == K::ball_pixel) lights.push_back(ball_pixel_light(plan, *cond, l));
      if (l.kind == K::position)
        fail(
            "{}: condition '{}': a light given by position (near lights) is for the free-form "
            "pipeline; an office room's manual lights are theta/phi, pixel, rect or ball_pixel "
            "on its probe",
            l.loc.str(), cond->id.value);
    }
    conditions.push_back({{"id", cond->id.value}, {"lights", lights}});
  }
  const bool energy = method == "masks" || method == "energy";
  json p = section(pipeline, "find_lights");
  p["method"] = energy ? "energy" : method;
  if (energy) p["direction"] = direction;
  p["conditions"] = conditions;
  return b.add("find_lights", "lights", p, {{"probes", in.probes}}, where(pipeline, "find_lights"));
}

/// The mask-set slots and params of basis node `bp`/`slots`: the set find_lights.mask_set
/// names, or low_freq and high_freq with auto (decided per env map by the lighting_basis stage
/// from the map's measured bright-energy fraction).
void add_mask_sets(Plan& plan, const PipelineManifest& pipeline, const CaptureManifest& capture,
                   const OfficeRelightInputs& in, json& bp, std::vector<Slot>& slots) {
  const manifest::StageParams* fl = pipeline.stage("find_lights");
  const std::string want =
      fl && fl->params.contains("mask_set")
          ? fl->params["mask_set"].get<std::string>()
          : (capture.mask_sets.size() == 1 ? capture.mask_sets.front().name.value : "auto");
  auto set_inputs = [&](const manifest::MaskSet& set, json& mask_of) {
    std::vector<core::InputRef> files;
    mask_of = json::array();
    for (std::size_t k = 0; k < in.conditions.size(); ++k)
      for (const auto& m : set.masks)
        if (m.condition.value == in.conditions[k]->id.value) {
          files.push_back(core::source(m.image.value));
          mask_of.push_back(static_cast<int>(k));
        }
    return files;
  };
  auto find_set = [&](const std::string& name) -> const manifest::MaskSet* {
    for (const auto& s : capture.mask_sets)
      if (s.name.value == name) return &s;
    return nullptr;
  };
  std::string chosen = want;
  if (want == "auto" && (!find_set("low_freq") || !find_set("high_freq"))) {
    if (capture.mask_sets.size() != 1)
      fail("{}: find_lights.mask_set auto needs mask sets named low_freq and high_freq in {}",
           where(pipeline, "find_lights"), capture.file.string());
    chosen = capture.mask_sets.front().name.value;
    plan.decisions["find_lights.mask_set"] = {
        {"value", chosen}, {"reason", "auto, but the capture has only this mask set"}};
  }
  if (chosen == "auto") {
    json mo_lo, mo_hi;
    slots.push_back({"masks_low", set_inputs(*find_set("low_freq"), mo_lo)});
    slots.push_back({"masks_high", set_inputs(*find_set("high_freq"), mo_hi)});
    if (mo_lo != mo_hi)
      fail("{}: the low_freq and high_freq mask sets must cover the same conditions",
           capture.file.string());
    bp["mask_of"] = mo_lo;
    bp["mask_set"] = "auto";
    return;
  }
  const auto* set = find_set(chosen);
  if (!set)
    fail("{}: find_lights.mask_set '{}' is not a mask set of {}", where(pipeline, "find_lights"),
         chosen, capture.file.string());
  json mo;
  slots.push_back({"masks", set_inputs(*set, mo)});
  bp["mask_of"] = mo;
}

/// Overlapping conditions (full - half window) as [k, j] index pairs: each keeps only its own
/// part of the mask.
json overlap_pairs(const OfficeRelightInputs& in) {
  json pairs = json::array();
  const int n = static_cast<int>(in.conditions.size());
  for (int k = 0; k < n; ++k) {
    const Condition* c = in.conditions[static_cast<std::size_t>(k)];
    if (!c->overlap_of) continue;
    for (int j = 0; j < n; ++j)
      if (in.conditions[static_cast<std::size_t>(j)]->id.value == c->overlap_of->value)
        pairs.push_back({k, j});
  }
  return pairs;
}

/// optimise/<e>: the basis weights `basis` refined (thesis 5.7), published as optimise/<e>.json.
NodeHandle add_optimise(NodeBuilder& b, const PipelineManifest& pipeline,
                        const OfficeRelightInputs& in, const std::string& e,
                        const NodeHandle& basis) {
  json op = section(pipeline, "optimise");
  const json lower = user_param(pipeline, "optimise", "lower");
  if (lower != 0.0)
    fail("{}: optimise.lower must be 0 (weights are non-negative), found {}",
         where(pipeline, "optimise"), lower.dump());
  if (op.value("solver", "") == "nlopt") op["solver"] = "lbfgs";  // the NLopt algorithm
  std::vector<Slot> slots = {{"envmap", {basis.out("envmap")}},
                             {"weights", {basis.out("weights")}},
                             {"angles", {basis.out("angles")}}};
  // The probes basis and the masks objectives irradiance/radiance (the reconstruction by the
  // conditions' real light) read the probes; eq. 5.12 (objective thesis) the masks.
  if (user_param(pipeline, "optimise", "basis") == "probes") {
    slots.push_back({"probes", in.probes});
  } else {
    slots.push_back({"masks", {basis.out("masks")}});
    if (user_param(pipeline, "optimise", "objective") != "thesis")
      slots.push_back({"probes", in.probes});
  }
  const NodeHandle o =
      b.add("optimise", "optimise/" + e, op, std::move(slots), where(pipeline, "optimise"));
  b.publish(o, "report", "optimise/" + e + ".json");
  return o;
}

}  // namespace

void plan_office_relighting(NodeBuilder& b, Plan& plan, const PipelineManifest& pipeline,
                            const CaptureManifest& capture, const OfficeRelightInputs& in) {
  if (in.conditions.size() != in.objects.size() || in.conditions.size() != in.probes.size() ||
      in.conditions.empty())
    fail(
        "{}: office relighting needs one object image and one probe per condition ({} "
        "conditions, {} images, {} probes)",
        capture.file.string(), in.conditions.size(), in.objects.size(), in.probes.size());
  // 4. The reflectance field: the processed object images, in condition order (stages.stack:
  // precision; the images are merged linear radiance, so linearise is none).
  json sp = section(pipeline, "stack");
  const json linearise = user_param(pipeline, "stack", "linearise", "none");
  if (linearise != "none" && linearise != "auto")
    fail("{}: stack.linearise '{}' does not apply to office rooms: the stack holds merged, linear "
         "HDR images (give none or auto)",
         where(pipeline, "stack"), linearise.get<std::string>());
  sp["linearise"] = "none";
  sp["image_scale"] = in.image_scale;
  const NodeHandle stack =
      b.add("stack", "stack", sp, {{"images", in.objects}}, capture.file.string());

  // 5. Lighting basis: Voronoi cells of found directions, or masks (one set, or two with auto).
  std::string method = user_param(pipeline, "find_lights", "method").get<std::string>();
  if (method == "file")
    fail("{}: find_lights.method 'file' is for light-stage captures",
         where(pipeline, "find_lights"));
  const std::string direction = user_param(pipeline, "find_lights", "direction").get<std::string>();
  std::optional<NodeHandle> lights;
  if (method != "masks" || capture.mask_sets.empty()) {
    if (method == "masks")
      plan.decisions["find_lights.method"] = {
          {"value", direction},
          {"reason",
           "the capture has no mask_sets: Voronoi cells of the energy " + direction +
               " of each probe"}};
    lights = add_find_lights(b, plan, pipeline, in, method, direction);
  }
  // Weights in probe units (each mask's env energy over the condition's own probe energy in
  // it) make relit frames physical; envmap is eq. 5.9 as the thesis wrote it.
  const json basis_user = section(pipeline, "lighting_basis");
  const std::string units = user_param(pipeline, "lighting_basis", "units").get<std::string>();
  const bool optimise = pipeline.stage("optimise") != nullptr;
  // stages.integrate: point (eq. 5.7) or Gaussian (eq. 5.8) integration of the Voronoi cells.
  std::string integration = in.integrate_section
                                ? user_param(pipeline, "integrate", "kind").get<std::string>()
                                : "point";
  if (integration == "gaussian") integration = "gaussian_angular";
  const json sigma = user_param(pipeline, "integrate", "sigma");
  if (!sigma.is_number())
    fail("{}: integrate.sigma must be a number of degrees, found {}", where(pipeline, "integrate"),
         sigma.dump());
  const manifest::StageParams* integ = in.integrate_section ? pipeline.stage("integrate") : nullptr;
  if (integ != nullptr && integ->params.contains("intensities"))
    fail("{}: integrate.intensities does not apply to office rooms (eq. 5.7 and 5.8 weigh the "
         "conditions' cells without light intensities)",
         integ->where("intensities").str());
  if (integration != "point" && !lights)
    fail(
        "{}: integrate.kind '{}' weights Voronoi cells around their light (eq. 5.8), but this "
        "basis is the capture's masks (eq. 5.9); use find_lights.method manual, importance or "
        "energy, or integrate.kind point",
        where(pipeline, "integrate"), integration);
  std::set<std::string> used;
  for (const auto& env : pipeline.render.envmaps) {
    const std::string e = env_name(env.value, used);
    const std::string loc = env.loc.str();
    json bp = working_resolution(pipeline);
    bp["conditions"] = static_cast<int>(in.conditions.size());
    bp["condition_ids"] = json::array();
    for (const Condition* c : in.conditions) bp["condition_ids"].push_back(c->id.value);
    bp["dark_index"] = in.dark_index;
    bp["rotations_deg"] = rotations_deg(pipeline);
    for (const auto& [k, v] : basis_user.items()) bp[k] = v;
    bp["units"] = units;
    std::vector<Slot> slots;
    const core::InputRef envmap = core::source(env.value);
    if (lights) {
      const NodeHandle cells =
          b.add("voronoi", "cells/" + e, working_resolution(pipeline),
                {{"lights", {lights->out("directions")}}, {"envmap", {envmap}}}, loc);
      b.publish(cells, "preview", "cells/" + e + ".png");
      slots = {{"envmap", {cells.out("envmap")}},
               {"cells", {cells.out("cells")}},
               {"lights", {lights->out("lights")}}};
      bp["integration"] = integration;
      if (integration == "gaussian_angular") bp["sigma"] = sigma;
      if (integration == "gaussian_pixel")
        bp["variance"] = user_param(pipeline, "integrate", "variance");
      if (integration != "point") slots.push_back({"directions", {lights->out("directions")}});
    } else {
      if (user_param(pipeline, "subtract", "overlaps", true).get<bool>()) {
        const json pairs = overlap_pairs(in);
        if (!pairs.empty()) bp["overlaps"] = pairs;
      }
      slots = {{"envmap", {envmap}}};
      add_mask_sets(plan, pipeline, capture, in, bp, slots);
    }
    if (units == "probe") slots.push_back({"probes", in.probes});
    const NodeHandle basis = b.add("lighting_basis", "basis/" + e, bp, std::move(slots),
                                   where(pipeline, "lighting_basis"));
    b.publish(basis, "report", "basis/" + e + ".json");
    const NodeHandle weights = optimise ? add_optimise(b, pipeline, in, e, basis) : basis;
    const std::vector<Slot> relight = {{"stack", {stack.out("stack")}},
                                       {"weights", {weights.out("weights")}},
                                       {"angles", {weights.out("angles")}}};
    add_display_nodes(b, plan, pipeline, capture, e, loc, relight, basis.out("envmap"));
    if (!object_frames_wanted(pipeline, capture)) continue;
    const NodeHandle r = b.add("relight", "relight/" + e, relight_params(pipeline), relight, loc);

    // Synthetic captures: the analytic scene under the same working-resolution map and
    // rotations, times synth's recorded radiance -> merged-image scale (the reference
    // condition's first bracket), against the relit frames within the object mask.
    if (capture.ground_truth && units != "probe")
      plan.decisions["truth.units"] = {
          {"value", units},
          {"reason",
           "lighting_basis.units is envmap (eq. 5.9 as written): relit frames are in radiance x "
           "sr x image units, so metrics against truth measure the scale, not the method"}};
    add_truth_nodes(b, pipeline, capture, e, env.value, r.out("relit"), in.truth_scale);
  }
}

}  // namespace relight::plan
