// The office-room planner (thesis chapter 5): turns an office-room capture and an office_room
// pipeline into the stage graph
//
//   hdr/<c> ──┬─ colour/<c> (tinted) ─┬─ sub/<c>/object ───────────── stack ── relight/<env> ─
//   frames probe/<c> ┘ (merge, unwrap)      └─ sub/<c>/probe ─┬─ lights ── cells/<env> ─┐       │
//                                                      └──────────── basis/<env> ── optimise/<env>
//
// plus, for synthetic captures with ground_truth, truth/<env> (the analytic scene times synth's
// recorded radiance -> merged-image scale, truth/office_room.json's linear_scale) and
// evaluate/truth/<env> (-> metrics.json). Everything after subtraction is
// plan_office_relighting (plan_office_room.h), for planners that reuse the office method.
// Weights are in probe units by default (lighting_basis.units): each mask's env-map energy
// over the condition's own probe energy in it, so relit frames are in the capture's radiance
// units and comparable with ground truth; `units: envmap` is eq. 5.9 as the thesis wrote it.
// Only what the capture needs is planned ("model only what a scene requires"): no colour node
// without a tinted condition, no subtraction without a dark room or an overlap, no relighting
// without probes and env maps (a capture of brackets alone, like captures/memorial_debevec,
// just merges and publishes hdr/<c>.exr), no optimise node unless the pipeline lists it.
// Exposures: every bracket's relative exposure t (ISO/100) / N^2 is divided by the reference
// condition's, so merged radiances are in the reference picture's units (thesis 5.4.1; this is
// what makes a Program-mode capture consistent). Aperture and ISO the manifest leaves out are
// read from the first bracket's EXIF block (a bracket's missing shutter is filled from its
// EXIF exposure time by the manifest loader); a disagreement is a warning and the manifest
// wins.
#include "plan/office_room.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "plan/plan.h"
#include "plan/common.h"
#include "plan/exposure.h"
#include "math/probe.h"
#include "math/sphere.h"
#include "stages/highlight_direction.h"

namespace relight::plan {
namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;
using nlohmann::json;

json hdr_params(const PipelineManifest& pipeline, const CaptureManifest& capture,
                const std::vector<double>& exposures, double reference) {
  json p = {{"response", manifest::response_name(capture.camera.response.value)},
            {"gamma", capture.camera.gamma.value},
            {"smoothness", capture.camera.smoothness.value}};
  json ex = json::array();
  for (double e : exposures) ex.push_back(e / reference);
  p["exposures"] = ex;
  if (capture.invalid_pixels.color) {
    const auto& c = capture.invalid_pixels.color->value;
    p["invalid_colour"] = {c[0], c[1], c[2]};
  }
  const json user = stage_params(pipeline, "hdr_merge");
  if (user.contains("saturation")) p["high"] = user["saturation"];
  if (user.contains("darkness")) p["low"] = user["darkness"];
  if (user.contains("samples")) p["samples"] = user["samples"];
  if (user.contains("domain")) p["domain"] = user["domain"];
  if (user.contains("weighting") && user["weighting"] != "hat")
    fail("{}: hdr_merge.weighting '{}' is not supported by the office-room pipeline; use hat",
         where(pipeline, "hdr_merge"), user["weighting"].get<std::string>());
  if (exposures.size() == 1 && capture.camera.response.value == manifest::Response::calibrate)
    p["response"] = "linear";  // one picture cannot calibrate a curve: taken as linear HDR
  return p;
}

bool is_float_image(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e == ".exr" || e == ".hdr" || e == ".pfm";
}

}  // namespace

Plan plan_office_room(const PipelineManifest& pipeline, const CaptureManifest& capture,
                      const PlanInputs& inputs) {
  if (capture.conditions.empty())
    fail("{}: an office_room pipeline needs a capture with conditions, but {} has none",
         pipeline.kind.loc.str(), capture.file.string());
  Plan plan;
  core::Graph& g = plan.graph;
  const Condition* ref = capture.reference();
  if (ref == nullptr) fail("{}: the capture has no reference condition", capture.file.string());
  const Condition* dark = capture.dark_room();
  const auto ref_settings = condition_settings(*ref, inputs, plan.decisions);
  const double ref_exposure = bracket_exposures(ref->brackets, *ref, ref_settings, inputs).front();

  // 1. HDR of the object and the probe of every condition, in reference units.
  struct Planned {
    const Condition* c;
    core::InputRef object;
    std::optional<core::InputRef> probe;
  };
  std::vector<Planned> conds;
  bool any_probe = false;
  for (const Condition& c : capture.conditions) {
    const auto s = condition_settings(c, inputs, plan.decisions);
    const std::string id = c.id.value;
    core::Node n =
        stage_node("hdr/" + id, "hdr_merge",
                   hdr_params(pipeline, capture,
                              bracket_exposures(c.brackets, c, s, inputs, &plan.decisions), ref_exposure),
                   c.loc.str());
    std::vector<core::InputRef> files;
    for (const auto& b : c.brackets) files.push_back(core::source(b.image.value));
    n.inputs.push_back({"brackets", std::move(files)});
    if (capture.invalid_pixels.mask)
      n.inputs.push_back({"valid_mask", {core::source(capture.invalid_pixels.mask->value)}});
    n.outputs = {"radiance.exr", "confidence.exr", "flags.exr", "hdr_merge.json"};
    g.add(std::move(n));
    g.publish("hdr/" + id, "radiance.exr", "hdr/" + id + ".exr");
    g.publish("hdr/" + id, "confidence.exr", "hdr/" + id + ".confidence.exr");
    g.publish("hdr/" + id, "hdr_merge.json", "hdr/" + id + ".json");
    Planned pc{&c, core::output_of("hdr/" + id, "radiance.exr"), std::nullopt};
    if (c.probe) {
      any_probe = true;
      const manifest::Probe& pr = *c.probe;
      core::InputRef merged = core::source(pr.brackets.front().image.value);
      const bool single_hdr = pr.brackets.size() == 1 && is_float_image(pr.brackets[0].image.value);
      if (!single_hdr || pr.brackets.front().shutter || pr.brackets.front().stops) {
        core::Node h = stage_node(
            "hdr_probe/" + id, "hdr_merge",
            hdr_params(pipeline, capture, bracket_exposures(pr.brackets, c, s, inputs), ref_exposure),
            pr.loc.str());
        std::vector<core::InputRef> pf;
        for (const auto& b : pr.brackets) pf.push_back(core::source(b.image.value));
        h.inputs.push_back({"brackets", std::move(pf)});
        h.outputs = {"radiance.exr", "confidence.exr", "flags.exr", "hdr_merge.json"};
        g.add(std::move(h));
        merged = core::output_of("hdr_probe/" + id, "radiance.exr");
      }
      if (pr.format.value == manifest::ProbeFormat::mirror_ball) {
        json up = stage_params(pipeline, "probe_unwrap");
        up["circle"] = {pr.circle->value.cx, pr.circle->value.cy, pr.circle->value.r};
        core::Node u = stage_node("probe/" + id, "probe_unwrap", up, pr.loc.str());
        u.inputs = {{"ball", {merged}}};
        u.outputs = {"latlong.exr"};
        g.add(std::move(u));
        merged = core::output_of("probe/" + id, "latlong.exr");
      }
      pc.probe = merged;
    }
    conds.push_back(pc);
  }

  // 2. Colour scaling of tinted conditions from the wall patch (5.4.2).
  const json colour_user = stage_params(pipeline, "colour_scale");
  if (colour_user.value("statistic", "mean") != "mean")
    fail("{}: colour_scale.statistic '{}' is not supported; the patch mean (eq. 5.1-5.3) is",
         where(pipeline, "colour_scale"), colour_user["statistic"].get<std::string>());
  for (Planned& pc : conds) {
    if (!pc.c->tinted.value) continue;
    if (capture.colour_patches.empty())
      fail(
          "{}: condition '{}' is tinted but the capture has no colour_patches to derive its "
          "colour scaling from",
          pc.c->tinted.loc.str(), pc.c->id.value);
    const manifest::ColourPatch* patch = &capture.colour_patches.front();
    if (colour_user.contains("patch")) {
      patch = nullptr;
      for (const auto& cp : capture.colour_patches)
        if (cp.name.value == colour_user["patch"].get<std::string>()) patch = &cp;
      if (patch == nullptr)
        fail("{}: colour_scale.patch '{}' is not a colour patch of {}",
             where(pipeline, "colour_scale"), colour_user["patch"].get<std::string>(),
             capture.file.string());
    }
    const auto& r = patch->rect.value;
    const std::string id = "colour/" + pc.c->id.value;
    core::Node n =
        stage_node(id, "colour_scale", {{"rect", {r.x, r.y, r.w, r.h}}}, pc.c->tinted.loc.str());
    std::vector<core::InputRef> targets = {pc.object};
    if (pc.probe) targets.push_back(*pc.probe);
    n.inputs = {{"tinted", {pc.object}},
                {"reference", {core::output_of("hdr/" + ref->id.value, "radiance.exr")}},
                {"targets", targets}};
    n.outputs = {"scaled_0.exr", "colour_scale.json"};
    if (pc.probe) n.outputs.push_back("scaled_1.exr");
    g.add(std::move(n));
    pc.object = core::output_of(id, "scaled_0.exr");
    if (pc.probe) pc.probe = core::output_of(id, "scaled_1.exr");
  }

  // 3. Overlap (full - half) and indirect-light (- dark room) removal, after scaling.
  const json sub_user = stage_params(pipeline, "subtract");
  const bool indirect = sub_user.value("indirect", true);
  const bool overlaps = sub_user.value("overlaps", true);
  std::vector<Planned> scaled = conds;  // before subtraction: the subtrahends
  auto find = [&](const std::string& cid) -> const Planned* {
    for (const Planned& p : scaled)
      if (p.c->id.value == cid) return &p;
    return nullptr;
  };
  for (Planned& pc : conds) {
    const Planned* minus = nullptr;
    if (overlaps && pc.c->overlap_of)
      minus = find(pc.c->overlap_of->value);  // dark cancels
    else if (indirect && dark != nullptr && pc.c != dark)
      minus = find(dark->id.value);
    if (minus == nullptr) continue;
    const std::string id = "sub/" + pc.c->id.value;
    core::Node o = stage_node(id + "/object", "subtract", json::object(), pc.c->loc.str());
    o.inputs = {{"minuend", {pc.object}}, {"subtrahends", {minus->object}}};
    o.outputs = {"difference.exr", "subtract.json"};
    g.add(std::move(o));
    pc.object = core::output_of(id + "/object", "difference.exr");
    if (pc.probe && minus->probe) {
      core::Node p = stage_node(id + "/probe", "subtract", json::object(), pc.c->loc.str());
      p.inputs = {{"minuend", {*pc.probe}}, {"subtrahends", {*minus->probe}}};
      p.outputs = {"difference.exr", "subtract.json"};
      g.add(std::move(p));
      pc.probe = core::output_of(id + "/probe", "difference.exr");
    }
  }

  if (!any_probe || pipeline.render.envmaps.empty()) {
    plan.decisions["relight"] = {
        {"value", false},
        {"reason", any_probe ? "render.envmaps is empty" : "the capture has no light probes"}};
    return plan;
  }
  for (const Planned& pc : conds)
    if (!pc.probe)
      fail("{}: condition '{}' has no probe; relighting needs every condition's probe",
           pc.c->loc.str(), pc.c->id.value);

  OfficeRelightInputs in;
  for (const Planned& pc : conds) {
    in.conditions.push_back(pc.c);
    in.objects.push_back(pc.object);
    in.probes.push_back(*pc.probe);
    if (pc.c == dark) in.dark_index = static_cast<int>(in.conditions.size()) - 1;
  }
  // The image scale applies to the merged, scaled and subtracted object radiance (linear), in
  // the stack: HDR merge, colour patches and subtraction stay at capture resolution.
  in.image_scale = pipeline.render.image_scale.value;
  in.truth_scale = inputs.truth_scale;
  plan_office_relighting(plan, pipeline, capture, in);
  return plan;
}

void plan_office_relighting(Plan& plan, const PipelineManifest& pipeline,
                            const CaptureManifest& capture, const OfficeRelightInputs& in) {
  core::Graph& g = plan.graph;
  if (in.conditions.size() != in.objects.size() || in.conditions.size() != in.probes.size() ||
      in.conditions.empty())
    fail(
        "{}: office relighting needs one object image and one probe per condition ({} "
        "conditions, {} images, {} probes)",
        capture.file.string(), in.conditions.size(), in.objects.size(), in.probes.size());
  // 4. The reflectance field: the processed object images, in condition order.
  {
    core::Node n =
        stage_node("stack", "stack", {{"linearise", "none"}, {"image_scale", in.image_scale}},
                   capture.file.string());
    n.inputs = {{"images", in.objects}};
    n.outputs = {"stack.rla"};
    g.add(std::move(n));
  }

  // 5. Lighting basis: Voronoi cells of found directions, or masks (one set, or two with auto).
  const json fl = stage_params(pipeline, "find_lights");
  std::string method = fl.value("method", "masks");
  if (method == "file")
    fail("{}: find_lights.method 'file' is for light-stage captures",
         where(pipeline, "find_lights"));
  const std::string direction = fl.value("direction", "centroid");
  const int n_cond = static_cast<int>(in.conditions.size());
  const int dark_index = in.dark_index;
  json rotations = json::array();
  for (double a : pipeline.render.rotations.value) rotations.push_back(a);
  json res = json::object();
  if (pipeline.render.working_resolution) {
    res["width"] = pipeline.render.working_resolution->value[0];
    res["height"] = pipeline.render.working_resolution->value[1];
  }
  const std::vector<core::InputRef>& probes = in.probes;
  if (method != "masks" || capture.mask_sets.empty()) {
    if (method == "masks")
      plan.decisions["find_lights.method"] = {{"value", direction},
                                              {"reason",
                                               "the capture has no mask_sets: Voronoi cells of the "
                                               "energy " +
                                                   direction + " of each probe"}};
    json conditions = json::array();
    for (const Condition* cond : in.conditions) {
      json lights = json::array();
      for (const auto& l : cond->lights) {
        using K = manifest::LightSelection::Kind;
        if (l.kind == K::direction) lights.push_back({{"theta", l.theta}, {"phi", l.phi}});
        if (l.kind == K::pixel) lights.push_back({{"pixel", {l.pixel[0], l.pixel[1]}}});
        if (l.kind == K::rect)
          lights.push_back({{"rect", {l.rect.x, l.rect.y, l.rect.w, l.rect.h}}});
        if (l.kind == K::ball_pixel) {
          // A point clicked on the mirror-ball image: the direction that pixel of the ball
          // shows (the unwrap's own mapping), given to find_lights as theta/phi.
          const manifest::Probe* pr = cond->probe ? &*cond->probe : nullptr;
          if (pr == nullptr || pr->format.value != manifest::ProbeFormat::mirror_ball ||
              !pr->circle)
            fail(
                "{}: condition '{}': lights[].ball_pixel is a pixel of the mirror-ball probe "
                "image, but the condition's probe is not a mirror ball with a circle; give "
                "theta/phi, or pixel/rect on the lat-long probe",
                l.loc.str(), cond->id.value);
          const auto& cc = pr->circle->value;
          const math::Circle circle{cc.cx, cc.cy, cc.r};
          const math::DiskPoint dp =
              math::disk_from_image_coord(circle, l.pixel[0] + 0.5, l.pixel[1] + 0.5);
          if (dp.a * dp.a + dp.b * dp.b > 1.0)
            fail(
                "{}: condition '{}': lights[].ball_pixel [{}, {}] lies outside the ball's "
                "circle [{}, {}, {}] (pixel centres at integer coordinates)",
                l.loc.str(), cond->id.value, l.pixel[0], l.pixel[1], cc.cx, cc.cy, cc.r);
          const math::SphericalAngles a = math::angles_from_direction(
              stages::direction_from_ball_pixel(circle, l.pixel[0], l.pixel[1]));
          lights.push_back({{"theta", a.theta}, {"phi", a.phi}});
          plan.decisions["find_lights." + cond->id.value + ".ball_pixel"].push_back(
              {{"ball_pixel", {l.pixel[0], l.pixel[1]}},
               {"theta_deg", a.theta * 180.0 / math::kPi},
               {"phi_deg", a.phi * 180.0 / math::kPi}});
        }
      }
      conditions.push_back({{"id", cond->id.value}, {"lights", lights}});
    }
    const bool energy = method == "masks" || method == "energy";
    json p = {{"method", energy ? direction : method}, {"conditions", conditions}};
    for (const char* k : {"samples", "clusters", "seed"})
      if (fl.contains(k)) p[k] = fl[k];
    core::Node n = stage_node("lights", "find_lights", p, where(pipeline, "find_lights"));
    n.inputs = {{"probes", probes}};
    n.outputs = {"directions.json", "lights.json"};
    g.add(std::move(n));
    method = "voronoi";
  }
  // Weights in probe units (each mask's env energy over the condition's own probe energy in it)
  // make relit frames physical; envmap is eq. 5.9 as the thesis wrote it.
  const json lb_user = stage_params(pipeline, "lighting_basis");
  const std::string units = lb_user.value("units", "probe");
  if (units != "probe" && units != "envmap")
    fail("{}: lighting_basis.units must be probe or envmap, found '{}'",
         where(pipeline, "lighting_basis"), units);
  const json opt_user = stage_params(pipeline, "optimise");
  const bool optimise = pipeline.stage("optimise") != nullptr;
  const json relight = relight_params(pipeline);
  std::set<std::string> used;
  for (const auto& env : pipeline.render.envmaps) {
    const std::string e = env_name(env.value, used);
    const std::string loc = env.loc.str();
    json bp = res;
    bp["conditions"] = n_cond;
    bp["dark_index"] = dark_index;
    bp["rotations_deg"] = rotations;
    for (const char* k : {"threshold", "residual", "white_is_light"})
      if (lb_user.contains(k)) bp[k] = lb_user[k];
    bp["units"] = units;
    core::Node b =
        stage_node("basis/" + e, "lighting_basis", bp, where(pipeline, "lighting_basis"));
    core::InputRef envmap = core::source(env.value);
    if (method == "voronoi") {
      core::Node cells = stage_node("cells/" + e, "voronoi", res, loc);
      cells.inputs = {{"lights", {core::output_of("lights", "directions.json")}},
                      {"envmap", {envmap}}};
      cells.outputs = {"cells.rla", "envmap.exr", "cells.png"};
      g.add(std::move(cells));
      g.publish("cells/" + e, "cells.png", "cells/" + e + ".png");
      b.inputs = {{"envmap", {core::output_of("cells/" + e, "envmap.exr")}},
                  {"cells", {core::output_of("cells/" + e, "cells.rla")}},
                  {"lights", {core::output_of("lights", "lights.json")}}};
    } else {
      // Overlapping conditions (full - half window) keep only their own part of the mask.
      const json sub_user = stage_params(pipeline, "subtract");
      if (sub_user.value("overlaps", true)) {
        json pairs = json::array();
        for (int k = 0; k < n_cond; ++k) {
          const Condition* c = in.conditions[static_cast<std::size_t>(k)];
          if (!c->overlap_of) continue;
          for (int j = 0; j < n_cond; ++j)
            if (in.conditions[static_cast<std::size_t>(j)]->id.value == c->overlap_of->value)
              pairs.push_back({k, j});
        }
        if (!pairs.empty()) b.params["overlaps"] = pairs;
      }
      // Mask sets: the one asked for, or low_freq/high_freq with auto (decided per env map by
      // the lighting_basis stage from the map's measured bright-energy fraction).
      const std::string want =
          fl.value("mask_set", capture.mask_sets.size() == 1 ? capture.mask_sets.front().name.value
                                                             : std::string("auto"));
      auto set_inputs = [&](const manifest::MaskSet& set, json& mask_of) {
        std::vector<core::InputRef> files;
        mask_of = json::array();
        for (int k = 0; k < n_cond; ++k)
          for (const auto& m : set.masks)
            if (m.condition.value == in.conditions[static_cast<std::size_t>(k)]->id.value) {
              files.push_back(core::source(m.image.value));
              mask_of.push_back(k);
            }
        return files;
      };
      auto find_set = [&](const std::string& name) -> const manifest::MaskSet* {
        for (const auto& s : capture.mask_sets)
          if (s.name.value == name) return &s;
        return nullptr;
      };
      b.inputs = {{"envmap", {envmap}}};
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
        const auto* lo = find_set("low_freq");
        const auto* hi = find_set("high_freq");
        if (!lo || !hi)
          fail("{}: find_lights.mask_set auto needs mask sets named low_freq and high_freq in {}",
               where(pipeline, "find_lights"), capture.file.string());
        json mo_lo, mo_hi;
        b.inputs.push_back({"masks_low", set_inputs(*lo, mo_lo)});
        b.inputs.push_back({"masks_high", set_inputs(*hi, mo_hi)});
        if (mo_lo != mo_hi)
          fail("{}: the low_freq and high_freq mask sets must cover the same conditions",
               capture.file.string());
        b.params["mask_of"] = mo_lo;
        b.params["mask_set"] = "auto";
      } else {
        const auto* set = find_set(chosen);
        if (!set)
          fail("{}: find_lights.mask_set '{}' is not a mask set of {}",
               where(pipeline, "find_lights"), chosen, capture.file.string());
        json mo;
        b.inputs.push_back({"masks", set_inputs(*set, mo)});
        b.params["mask_of"] = mo;
      }
    }
    if (units == "probe") b.inputs.push_back({"probes", probes});
    b.outputs = {"weights.rla", "weights.json", "envmap.exr", "masks.rla", "basis.json"};
    g.add(std::move(b));
    g.publish("basis/" + e, "basis.json", "basis/" + e + ".json");
    std::string wnode = "basis/" + e;
    if (optimise) {
      json op = json::object();
      for (const char* k :
           {"space", "components", "upper", "basis", "ridge", "rescale", "objective", "normals"})
        if (opt_user.contains(k)) op[k] = opt_user[k];
      if (opt_user.contains("max_iterations")) op["max_evaluations"] = opt_user["max_iterations"];
      if (opt_user.value("lower", 0.0) != 0.0)
        fail("{}: optimise.lower must be 0 (weights are non-negative), found {}",
             where(pipeline, "optimise"), opt_user["lower"].dump());
      if (opt_user.contains("solver"))
        op["solver"] = opt_user["solver"] == "nlopt" ? json(opt_user.value("algorithm", "lbfgs"))
                                                     : opt_user["solver"];
      core::Node o = stage_node("optimise/" + e, "optimise", op, where(pipeline, "optimise"));
      o.inputs = {
          {"envmap", {core::output_of(wnode, "envmap.exr")}},
          {"weights",
           {core::output_of(wnode, "weights.rla"), core::output_of(wnode, "weights.json")}}};
      // The probes basis and the masks objectives irradiance/radiance (the reconstruction by
      // the conditions' real light) read the probes; eq. 5.12 (objective thesis) the masks.
      if (op.value("basis", "masks") == "probes") {
        o.inputs.push_back({"probes", probes});
      } else {
        o.inputs.push_back({"masks", {core::output_of(wnode, "masks.rla")}});
        if (op.value("objective", "irradiance") != "thesis") o.inputs.push_back({"probes", probes});
      }
      o.outputs = {"weights.rla", "weights.json", "optimise.json"};
      g.add(std::move(o));
      g.publish("optimise/" + e, "optimise.json", "optimise/" + e + ".json");
      wnode = "optimise/" + e;
    }
    core::Node r = stage_node("relight/" + e, "relight", relight, loc);
    r.inputs = {{"stack", {core::output_of("stack", "stack.rla")}},
                {"weights", {core::output_of(wnode, "weights.rla")}},
                {"angles", {core::output_of(wnode, "weights.json")}}};
    r.outputs = {"relit/"};
    g.add(std::move(r));
    add_display_nodes(plan, pipeline, capture, e, loc, core::output_of("basis/" + e, "envmap.exr"));

    // Synthetic captures: the analytic scene under the same working-resolution map and
    // rotations, times synth's recorded radiance -> merged-image scale (the reference
    // condition's first bracket), against the relit frames within the object mask.
    if (capture.ground_truth) {
      if (units != "probe")
        plan.decisions["truth.units"] = {
            {"value", units},
            {"reason",
             "lighting_basis.units is envmap (eq. 5.9 as written): relit frames are in radiance x "
             "sr x image units, so metrics against truth measure the scale, not the method"}};
    }
    add_truth_nodes(plan, pipeline, capture, e, core::output_of("basis/" + e, "envmap.exr"), wnode,
                    in.truth_scale);
  }
}

}  // namespace relight::plan
