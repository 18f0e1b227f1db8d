// The free-form planner (thesis 6.1): a hand-held light at a new place for every picture, a
// mirror ball in frame. Turns a capture with conditions and a free_form pipeline into
//
//   light/<c> (highlight_direction, one per condition) ── directions ─┬─ cells/<env> ─┐
//   [hdr/<c>] ── stack ──────────────────────────────────────────┼──── weights/<env>
//                                                                   └──── relight/<env> ── ...
//
// i.e. the light-stage graph (light_stage.cpp) with the directions found from each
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
// Exposures as the office planner reads them (exposure.h): aperture and ISO from the
// manifest, else the picture's EXIF block; a shutter the manifest leaves out comes from EXIF,
// one it gives is checked against EXIF (a warning in the plan's decisions when they differ).
// The hdr_merge nodes get stages.hdr_merge, as the office planner's do.
// With an object mask (and the background on) the stack holds only the object's pixels.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "artifacts/near_geometry_json.h"
#include "base/error.h"
#include "math/near_light.h"
#include "math/sphere.h"
#include "plan/basis_relight.h"
#include "plan/builder.h"
#include "plan/common.h"
#include "plan/exposure.h"
#include "plan/hdr.h"
#include "plan/plan.h"
#include "plan/stack.h"
#include "plan/voronoi_relight.h"

namespace relight::plan {
namespace {

using manifest::CaptureManifest;
using manifest::Condition;
using manifest::PipelineManifest;
using nlohmann::json;

/// The highlight_direction node of condition `c` given by hand (exactly one manual light).
/// A light given by position takes `reference_direction`, its direction from the reference
/// point (collect_directions gets the positions themselves).
NodeHandle manual_light_node(NodeBuilder& b, const Condition& c, const json& circle, bool ball,
                             const math::Vec3& reference_direction) {
  const std::string id = c.id.value;
  const std::string node = "light/" + id;
  using K = manifest::LightSelection::Kind;
  const manifest::LightSelection& l = c.lights.front();
  if (l.kind == K::direction || l.kind == K::position) {
    const math::Vec3 d =
        l.kind == K::position ? reference_direction : math::direction_from_angles(l.theta, l.phi);
    return b.add("highlight_direction", node,
                 {{"condition", id}, {"mode", "direction"}, {"direction", {d.x, d.y, d.z}}}, {},
                 l.loc.str());
  }
  if (l.kind == K::ball_pixel) {
    if (!ball || circle.is_null())
      fail(
          "{}: condition '{}': ball_pixel is a pixel of the mirror-ball image, but the "
          "condition has no mirror-ball probe with a circle; give the probe's circle or "
          "theta/phi instead",
          l.loc.str(), id);
    return b.add("highlight_direction", node,
                 {{"condition", id},
                  {"mode", "ball_pixel"},
                  {"circle", circle},
                  {"ball_pixel", {l.pixel[0], l.pixel[1]}}},
                 {}, l.loc.str());
  }
  fail(
      "{}: condition '{}': a free-form light is given as theta/phi (degrees), as the "
      "highlight's ball_pixel on the mirror-ball image or as a position, not as a {} of a "
      "lat-long probe",
      l.loc.str(), id, l.kind == K::pixel ? "pixel" : "rect");
}

/// The highlight_direction node of condition `c` (and its probe's hdr_probe/<c> when the ball
/// has several exposures or a curve to calibrate).
NodeHandle light_node(NodeBuilder& b, const PipelineManifest& pipeline,
                      const CaptureManifest& capture, const Condition& c,
                      const math::ExposureSettings& s, const PlanInputs& inputs,
                      const math::Vec3& reference_direction) {
  const std::string id = c.id.value;
  const manifest::Probe* probe = c.probe ? &*c.probe : nullptr;
  const bool ball = probe && probe->format.value == manifest::ProbeFormat::mirror_ball &&
                    !probe->brackets.empty();
  json circle;  // null: highlight_direction finds the ball
  if (ball && probe->circle) circle = {probe->circle->value.cx, probe->circle->value.cy, probe->circle->value.r};
  if (c.lights.size() > 1)
    fail(
        "{}: condition '{}' has {} manual lights; a free-form condition is lit by one hand-held "
        "light: give exactly one (theta/phi, ball_pixel or position)",
        c.lights[1].loc.str(), id, c.lights.size());
  if (c.lights.size() == 1) return manual_light_node(b, c, circle, ball, reference_direction);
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
  json p = section(pipeline, "highlight_direction");
  p["condition"] = id;
  p["mode"] = "detect";
  p["circle"] = circle;
  if (const auto fov = manifest::camera_fov_deg(capture.camera)) p["fov_deg"] = *fov;
  const core::InputRef camera_picture = core::source(probe->brackets.front().image.value);
  core::InputRef image = camera_picture;
  const bool single = probe->brackets.size() == 1;
  if (single && capture.camera.response.value != manifest::Response::calibrate) {
    p["response"] = manifest::response_name(capture.camera.response.value);
    p["gamma"] = capture.camera.gamma.value;
  } else {
    // Several exposures of the ball (or a curve to calibrate): merge them first.
    const NodeHandle h = add_hdr_merge(
        b, "hdr_probe/" + id,
        hdr_params(&pipeline, capture, bracket_exposures(probe->brackets, c, s, inputs), 1.0,
                   &c),
        probe->brackets, std::nullopt, probe->loc.str());
    image = h.out("radiance");
    p["response"] = "linear";
  }
  // A merged ball carries no EXIF: the camera's picture gives the lens (when fov_deg is not set).
  std::vector<Slot> slots = {{"ball", {image}}};
  if (!single || capture.camera.response.value == manifest::Response::calibrate)
    if (!p.contains("fov_deg")) slots.push_back({"exif", {camera_picture}});
  return b.add("highlight_direction", "light/" + id, p, slots, probe->loc.str());
}

/// The torch's positions (condition order) and the capture's geometry when every condition's
/// light is given by position (the manifest checks that it is all or none); none otherwise.
std::optional<math::NearLights> near_torch(const CaptureManifest& capture) {
  if (!capture.geometry) return std::nullopt;
  math::NearLights near;
  near.geometry = capture.geometry->value;
  for (const Condition& c : capture.conditions) {
    if (c.lights.size() != 1 || c.lights.front().kind != manifest::LightSelection::Kind::position)
      fail(
          "{}: condition '{}': the capture has a geometry (near lights), so its light must be "
          "given by position (lights: [{{position: [x, y, z]}}])",
          c.loc.str(), c.id.value);
    const auto& p = c.lights.front().position;
    near.positions.push_back({p[0], p[1], p[2]});
  }
  const std::string why = math::near_reference(near);
  if (!why.empty()) fail("{}: {}", capture.geometry->loc.str(), why);
  return near;
}

/// Refuses conditions the free-form pipeline cannot use; returns the reference condition.
const Condition& check_conditions(const PipelineManifest& pipeline,
                                  const CaptureManifest& capture) {
  if (capture.conditions.empty())
    fail(
        "{}: a free_form pipeline needs a capture with conditions (one picture per position of "
        "the hand-held light), but {} has none",
        pipeline.kind.loc.str(), capture.file.string());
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
  return *ref;
}

/// The stack of the object pictures, in the reference picture's units: the pictures
/// themselves (one per condition, all at one exposure: the thesis's manual mode) or each
/// condition merged first.
NodeHandle plan_stack(NodeBuilder& b, Plan& plan, const PipelineManifest& pipeline,
                      const CaptureManifest& capture, const Condition& ref,
                      const std::vector<math::ExposureSettings>& settings,
                      const PlanInputs& inputs) {
  // Relative exposures (shutter t (ISO/100) / N^2, shutters checked against EXIF).
  std::vector<std::vector<double>> object_exposures;
  double ref_exposure = 0.0;
  for (std::size_t k = 0; k < capture.conditions.size(); ++k) {
    const Condition& c = capture.conditions[k];
    object_exposures.push_back(
        bracket_exposures(c.brackets, c, settings[k], inputs, &plan.decisions));
    if (&c == &ref) ref_exposure = object_exposures.back().front();
  }
  bool direct = capture.camera.response.value == manifest::Response::gamma ||
                capture.camera.response.value == manifest::Response::linear;
  for (const auto& ex : object_exposures)
    if (ex.size() != 1 || std::abs(ex.front() / ref_exposure - 1.0) > 1e-9) direct = false;
  // With an object mask and the background composited the stack holds only the object's
  // pixels, as in the light stage.
  const bool compact = decide_compact_stack(plan, pipeline, capture);
  json params = {{"image_scale", pipeline.render.image_scale.value}};
  std::vector<core::InputRef> images;
  if (direct) {
    const json user = section(pipeline, "stack");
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
      const NodeHandle h = add_hdr_merge(
          b, "hdr/" + c.id.value, hdr_params(&pipeline, capture, object_exposures[k], ref_exposure, &c),
          c.brackets, std::nullopt, c.loc.str());
      images.push_back(h.out("radiance"));
    }
    plan.decisions["stack.input"] = {
        {"value", "hdr_merge"},
        {"reason",
         "brackets, exposures that differ between conditions or a non-gamma "
         "response: each condition merged into the reference picture's units"}};
  }
  return add_stack(b, pipeline, capture, params, std::move(images), compact, ref.loc.str());
}

}  // namespace

Plan plan_free_form(const PipelineManifest& pipeline, const CaptureManifest& capture,
                    const PlanInputs& inputs) {
  const Condition& ref = check_conditions(pipeline, capture);
  Plan plan;
  NodeBuilder b(plan.graph);

  // Aperture and ISO per condition (manifest, else EXIF), shared with the office planner.
  std::vector<math::ExposureSettings> settings;
  for (const Condition& c : capture.conditions)
    settings.push_back(condition_settings(c, inputs, plan.decisions));

  // Skipped pictures (on_uncertain: skip) own no Voronoi cell; the basis fits would take them
  // as samples, so they are refused there.
  if (section(pipeline, "highlight_direction").value("on_uncertain", "fail") == "skip" &&
      user_param(pipeline, "basis", "kind").get<std::string>() != "voronoi")
    fail(
        "{}: stages.highlight_direction.on_uncertain: skip works with Voronoi relighting "
        "(stages.basis.kind: voronoi) only: a basis fit would use the skipped pictures with a "
        "wrong light; give their lights by hand instead",
        where(pipeline, "highlight_direction"));

  // 1. One light direction per condition, then the light set voronoi/integrate take. Lights
  // given by position (near lights): their directions from the reference point, and the
  // positions and geometry for collect_directions.
  const std::optional<math::NearLights> near = near_torch(capture);
  json collect = json::object();
  if (near) {
    json positions = json::array();
    for (const math::Vec3& q : near->positions) positions.push_back({q.x, q.y, q.z});
    collect["near"] = {{"positions", positions},
                       {"geometry", artifacts::near_geometry_to_json(near->geometry)},
                       {"reference", static_cast<int>(&ref - capture.conditions.data())}};
    plan.decisions["near_lights"] = {
        {"value", "positions"},
        {"reason",
         "every condition's light is given by position: per-pixel directions and "
         "inverse-square gains, the torch's irradiance 1 at the reference point in the "
         "reference picture"}};
  }
  std::vector<core::InputRef> lights;
  for (std::size_t k = 0; k < capture.conditions.size(); ++k)
    lights.push_back(light_node(b, pipeline, capture, capture.conditions[k], settings[k], inputs,
                                near ? near->reference_directions[k] : math::Vec3{0, 0, 1})
                         .out("light"));
  const NodeHandle directions =
      b.add("collect_directions", "directions", collect, {{"lights", std::move(lights)}},
            capture.conditions.front().loc.str());
  b.publish(directions, "directions", "directions.json");
  b.publish(directions, "highlights", "highlights.json");

  // 2. The stack of the object pictures, in the reference picture's units.
  const NodeHandle stack = plan_stack(b, plan, pipeline, capture, ref, settings, inputs);

  // 3. Per env map: cells, weights (all rotations), relight, display, truth (as the light stage).
  add_relighting(b, plan, pipeline, capture, "free-form", directions, stack,
                         inputs.truth_scale);
  return plan;
}

}  // namespace relight::plan
