// The free-form planner (thesis 6.1): a hand-held light at a new place for every picture, a
// mirror ball in frame. Turns a capture with conditions and a free_form pipeline into
//
//   light/<c> (highlight_direction, one per condition) ── directions ─┬─ cells/<env> ─┐
//   [hdr/<c>] ── stack ──────────────────────────────────────────┼──── weights/<env>
//                                                                   └──── relight/<env> ── ...
//
// i.e. the light-stage graph (plan_light_stage.cpp) with the directions found from each
// condition's mirror-ball highlight instead of read from a file: Voronoi cells, point or
// Gaussian integration, relight with the exposure change in f-stops, background + frames, and
// truth + evaluate for synthetic captures. One highlight node per condition, so replacing one
// picture or adding one manual light reruns that node and what depends on the directions.
//
// Manual overrides (the capture's `lights:` on a condition, exactly one): theta/phi gives the
// direction, ball_pixel the highlight's pixel on the mirror-ball image; the picture is then
// not read. Object pictures: LDR pictures of one exposure (the thesis's manual mode) go
// straight into the stack, linearised with the camera's gamma; brackets, differing exposures
// or an sRGB/calibrated response go through hdr_merge first, in the reference's units.
// Exposures as the office planner reads them (plan_exposure.h): aperture and ISO from the
// manifest, else the picture's EXIF block; a shutter the manifest leaves out comes from EXIF,
// one it gives is checked against EXIF (a warning in the plan's decisions when they differ).
// With an object mask (and the background on) the stack holds only the object's pixels.
#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "plan/plan.h"
#include "plan/common.h"
#include "plan/exposure.h"
#include "math/sphere.h"

namespace relight::plan {
namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;
using nlohmann::json;

json hdr_params(const CaptureManifest& capture, const std::vector<double>& ex, double reference) {
  json p = {{"response", manifest::response_name(capture.camera.response.value)},
            {"gamma", capture.camera.gamma.value},
            {"smoothness", capture.camera.smoothness.value}};
  json e = json::array();
  for (double v : ex) e.push_back(v / reference);
  p["exposures"] = e;
  if (ex.size() == 1 && capture.camera.response.value == manifest::Response::calibrate)
    p["response"] = "linear";  // one picture cannot calibrate a curve: taken as linear
  return p;
}

/// The highlight_direction node of condition `c`.
core::Node light_node(const PipelineManifest& pipeline, const CaptureManifest& capture,
                      const Condition& c, const math::ExposureSettings& s,
                      const PlanInputs& inputs, core::Graph& g) {
  const std::string id = c.id.value;
  const std::string node = "light/" + id;
  const manifest::Probe* probe = c.probe ? &*c.probe : nullptr;
  const bool ball = probe && probe->format.value == manifest::ProbeFormat::mirror_ball &&
                    probe->circle && !probe->brackets.empty();
  json circle;
  if (ball) circle = {probe->circle->value.cx, probe->circle->value.cy, probe->circle->value.r};
  if (c.lights.size() > 1)
    fail(
        "{}: condition '{}' has {} manual lights; a free-form condition is lit by one hand-held "
        "light: give exactly one (theta/phi or ball_pixel)",
        c.lights[1].loc.str(), id, c.lights.size());
  if (c.lights.size() == 1) {
    using K = manifest::LightSelection::Kind;
    const manifest::LightSelection& l = c.lights.front();
    if (l.kind == K::direction) {
      const math::Vec3 d = math::direction_from_angles(l.theta, l.phi);
      return stage_node(node, "highlight_direction",
                        {{"condition", id}, {"mode", "direction"}, {"direction", {d.x, d.y, d.z}}},
                        l.loc.str());
    }
    if (l.kind == K::ball_pixel) {
      if (!ball)
        fail(
            "{}: condition '{}': ball_pixel is a pixel of the mirror-ball image, but the "
            "condition has no mirror-ball probe with a circle; give theta/phi instead",
            l.loc.str(), id);
      return stage_node(node, "highlight_direction",
                        {{"condition", id},
                         {"mode", "ball_pixel"},
                         {"circle", circle},
                         {"ball_pixel", {l.pixel[0], l.pixel[1]}}},
                        l.loc.str());
    }
    fail(
        "{}: condition '{}': a free-form light is given as theta/phi (degrees) or as the "
        "highlight's ball_pixel on the mirror-ball image, not as a {} of a lat-long probe",
        l.loc.str(), id, l.kind == K::pixel ? "pixel" : "rect");
  }
  if (!probe)
    fail(
        "{}: condition '{}' has neither a probe nor a manual light: the free-form pipeline needs "
        "the mirror ball (probe: {{image, circle}}) or 'lights: [{{theta: T, phi: P}}]'",
        c.loc.str(), id);
  if (!ball)
    fail(
        "{}: condition '{}': the free-form pipeline finds the light on a mirror ball (probe: "
        "{{image, circle}}); for a lat-long probe give the light by hand ('lights: [{{theta: T, "
        "phi: P}}]')",
        probe->loc.str(), id);
  json p = stage_params(pipeline, "highlight_direction");
  p["condition"] = id;
  p["mode"] = "detect";
  p["circle"] = circle;
  core::InputRef image = core::source(probe->brackets.front().image.value);
  const bool single = probe->brackets.size() == 1;
  if (single && capture.camera.response.value != manifest::Response::calibrate) {
    p["response"] = manifest::response_name(capture.camera.response.value);
    p["gamma"] = capture.camera.gamma.value;
  } else {
    // Several exposures of the ball (or a curve to calibrate): merge them first.
    core::Node h = stage_node("hdr_probe/" + id, "hdr_merge",
                              hdr_params(capture, bracket_exposures(probe->brackets, c, s, inputs), 1.0),
                              probe->loc.str());
    std::vector<core::InputRef> files;
    for (const auto& b : probe->brackets) files.push_back(core::source(b.image.value));
    h.inputs.push_back({"brackets", std::move(files)});
    h.outputs = {"radiance.exr", "confidence.exr", "flags.exr", "hdr_merge.json"};
    g.add(std::move(h));
    image = core::output_of("hdr_probe/" + id, "radiance.exr");
    p["response"] = "linear";
  }
  core::Node n = stage_node(node, "highlight_direction", p, probe->loc.str());
  n.inputs.push_back({"ball", {image}});
  return n;
}

}  // namespace

Plan plan_free_form(const PipelineManifest& pipeline, const CaptureManifest& capture,
                    const PlanInputs& inputs) {
  if (capture.conditions.empty())
    fail(
        "{}: a free_form pipeline needs a capture with conditions (one picture per position of "
        "the hand-held light), but {} has none",
        pipeline.kind.loc.str(), capture.file.string());
  Plan plan;
  core::Graph& g = plan.graph;
  const Condition* ref = capture.reference();
  if (ref == nullptr) fail("{}: the capture has no reference condition", capture.file.string());
  for (const Condition& c : capture.conditions) {
    if (c.role.value == manifest::Role::dark_room)
      fail(
          "{}: condition '{}' is a dark room: the free-form pipeline does not subtract indirect "
          "light (not supported); remove the condition or use the office_room pipeline",
          c.role.loc.str(), c.id.value);
    if (c.overlap_of)
      fail("{}: condition '{}': overlap_of is not supported by the free-form pipeline",
           c.overlap_of->loc.str(), c.id.value);
    if (c.brackets.empty())
      fail("{}: condition '{}' has no picture of the object", c.loc.str(), c.id.value);
  }

  // Aperture and ISO per condition (manifest, else EXIF), shared with the office planner.
  std::vector<math::ExposureSettings> settings;
  for (const Condition& c : capture.conditions)
    settings.push_back(condition_settings(c, inputs, plan.decisions));

  // 1. One light direction per condition, then the directions.json voronoi/integrate take.
  std::vector<core::InputRef> lights;
  for (std::size_t k = 0; k < capture.conditions.size(); ++k) {
    const Condition& c = capture.conditions[k];
    core::Node n = light_node(pipeline, capture, c, settings[k], inputs, g);
    n.outputs = {"light.json"};
    lights.push_back(core::output_of(n.id, "light.json"));
    g.add(std::move(n));
  }
  {
    core::Node n = stage_node("directions", "collect_directions", json::object(),
                              capture.conditions.front().loc.str());
    n.inputs = {{"lights", std::move(lights)}};
    n.outputs = {"directions.json", "highlights.json"};
    g.add(std::move(n));
    g.publish("directions", "directions.json", "directions.json");
    g.publish("directions", "highlights.json", "highlights.json");
  }

  // 2. The stack of the object pictures, in the reference picture's units.
  // Relative exposures (shutter t (ISO/100) / N^2, shutters checked against EXIF).
  std::vector<std::vector<double>> object_exposures;
  double ref_exposure = 0.0;
  for (std::size_t k = 0; k < capture.conditions.size(); ++k) {
    const Condition& c = capture.conditions[k];
    object_exposures.push_back(bracket_exposures(c.brackets, c, settings[k], inputs, &plan.decisions));
    if (&c == ref) ref_exposure = object_exposures.back().front();
  }
  bool direct = capture.camera.response.value == manifest::Response::gamma ||
                capture.camera.response.value == manifest::Response::linear;
  for (const auto& ex : object_exposures)
    if (ex.size() != 1 || std::abs(ex.front() / ref_exposure - 1.0) > 1e-9) direct = false;
  // With an object mask and the background composited (which replaces every pixel outside
  // the mask), the stack holds only the object's pixels, as in the light stage.
  const std::vector<core::InputRef> pixels = decide_compact_stack(plan, pipeline, capture);
  {
    const json user = stage_params(pipeline, "stack");
    json params = {{"precision", user.value("precision", "f32")},
                   {"image_scale", pipeline.render.image_scale.value}};
    std::vector<core::InputRef> images;
    if (direct) {
      params["linearise"] =
          user.value("linearise",
                     capture.camera.response.value == manifest::Response::gamma ? "auto" : "none");
      params["gamma"] = capture.camera.gamma.value;
      for (const Condition& c : capture.conditions)
        images.push_back(core::source(c.brackets.front().image.value));
      plan.decisions["stack.input"] = {
          {"value", "pictures"},
          {"reason",
           "one picture per condition, all at one exposure (manual mode): linearised in the "
           "stack, no HDR merge"}};
    } else {
      params["linearise"] = "none";
      for (std::size_t k = 0; k < capture.conditions.size(); ++k) {
        const Condition& c = capture.conditions[k];
        const std::string id = c.id.value;
        core::Node h =
            stage_node("hdr/" + id, "hdr_merge",
                       hdr_params(capture, object_exposures[k], ref_exposure), c.loc.str());
        std::vector<core::InputRef> files;
        for (const auto& b : c.brackets) files.push_back(core::source(b.image.value));
        h.inputs.push_back({"brackets", std::move(files)});
        h.outputs = {"radiance.exr", "confidence.exr", "flags.exr", "hdr_merge.json"};
        g.add(std::move(h));
        images.push_back(core::output_of("hdr/" + id, "radiance.exr"));
      }
      plan.decisions["stack.input"] = {
          {"value", "hdr_merge"},
          {"reason",
           "brackets, exposures that differ between conditions or a non-gamma "
           "response: each condition merged into the reference picture's units"}};
    }
    core::Node n = stage_node("stack", "stack", params, ref->loc.str());
    n.inputs.push_back({"images", std::move(images)});
    n.outputs = {"stack.rla"};
    if (!pixels.empty()) {
      n.inputs.push_back({"mask", {core::source(capture.object_mask->value)}});
      n.outputs.push_back("pixels.rla");
    }
    g.add(std::move(n));
  }

  // 3. Per env map: cells, weights (all rotations), relight, display, truth (as the light stage).
  add_voronoi_relighting(plan, pipeline, capture, "free-form", pixels, inputs.truth_scale);
  return plan;
}

}  // namespace relight::plan
