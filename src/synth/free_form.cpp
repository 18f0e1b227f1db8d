// The free_form capture kind: a hand-held light at scattered directions (thesis 6.1).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "artifacts/truth_record.h"
#include "base/error.h"
#include "math/latlong.h"
#include "math/probe.h"
#include "math/sphere.h"
#include "synth/camera.h"
#include "synth/capture_util.h"
#include "synth/captures.h"
#include "synth/random.h"
#include "synth/raster.h"
#include "synth/shading.h"

namespace relight::synth {
namespace {

constexpr double kDeg = math::kPi / 180.0;
constexpr double kGoldenAngle = 2.399963229728653;
constexpr double kTorchRadius = 3.0 * kDeg;  // angular radius of the hand-held light
constexpr double kTorchIrradiance = 6.0;     // at normal incidence
constexpr int kEnvWidth = 256;               // lat-long resolution the light is rasterised at
constexpr int kBallSamples = 4;              // per-axis supersampling of the ball
// The ball is shiny, not a perfect mirror (thesis 6.1.2: "the torchlight creates a widespread
// illuminated area on the mirror ball"): a wide glossy lobe around the mirror direction holds
// kGlareShare of the light's irradiance, and the light's reflection in the (glossy) table top
// shows as a second, smaller spot at the light's direction mirrored in the horizontal plane.
// Both reach the ball only: the object images see the light itself. Exposed for the object,
// the lobe saturates far beyond the light's own reflection, so the brightest pixel is wherever
// the saturated blob starts, not where the light is.
constexpr double kGlareSigma = 12.0 * kDeg;  // angular standard deviation of the glossy lobe
constexpr double kGlareShare = 0.5;
constexpr double kTableSigma = 4.0 * kDeg;  // the table top's reflection of the light
constexpr double kTableShare = 0.15;

bool in_phi(double phi, double lo, double hi) { return phi >= lo * kDeg && phi <= hi * kDeg; }

// Radiance of a normalised angular Gaussian lobe of standard deviation `sigma` around `axis`
// holding irradiance `power` (so that its integral over the sphere is about `power`).
double lobe(const math::Vec3& r, const math::Vec3& axis, double sigma, double power) {
  const double c = std::clamp(math::dot(r, axis), -1.0, 1.0);
  const double a = std::acos(c);
  return power / (2.0 * math::kPi * sigma * sigma) * std::exp(-0.5 * a * a / (sigma * sigma));
}

// Shiny (glare) part of the ball's reflection of the light at `d`: radiance seen along r.
double ball_glare(const math::Vec3& r, const math::Vec3& d) {
  const math::Vec3 table{d.x, -d.y, d.z};
  return lobe(r, d, kGlareSigma, kGlareShare * kTorchIrradiance) +
         lobe(r, table, kTableSigma, kTableShare * kTorchIrradiance);
}

// Mirror ball rendered into `frame` at `circle` (pixels) from a lat-long map plus the glare of
// the light at `light`, each pixel the mean of kBallSamples^2 rays so that a light smaller
// than a pixel of the ball still shows.
void draw_ball(Image& frame, const math::Circle& circle, const Image& map,
               const math::Vec3& light) {
  const int x0 = static_cast<int>(std::floor(circle.cx - circle.r));
  const int x1 = static_cast<int>(std::ceil(circle.cx + circle.r));
  const int y0 = static_cast<int>(std::floor(circle.cy - circle.r));
  const int y1 = static_cast<int>(std::ceil(circle.cy + circle.r));
  for (int y = std::max(0, y0); y < std::min(frame.height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(frame.width, x1); ++x) {
      double acc[3] = {0, 0, 0};
      int inside = 0;
      for (int b = 0; b < kBallSamples; ++b) {
        for (int a = 0; a < kBallSamples; ++a) {
          const math::DiskPoint p = math::disk_from_image_coord(
              circle, x + (a + 0.5) / kBallSamples, y + (b + 0.5) / kBallSamples);
          if (p.a * p.a + p.b * p.b > 1.0) continue;
          float v[3];
          const math::Vec3 r = math::ball_direction(p);
          math::sample_latlong(map, r, v);
          const double glare = ball_glare(r, light);
          for (int c = 0; c < 3; ++c) acc[c] += v[c] + glare;
          ++inside;
        }
      }
      if (inside == 0) continue;
      // Partial pixels at the rim blend with what is behind the ball.
      const double cover = static_cast<double>(inside) / (kBallSamples * kBallSamples);
      for (int c = 0; c < 3; ++c) {
        float& dst = frame.at(x, y, c);
        dst = static_cast<float>((1.0 - cover) * dst + acc[c] / (kBallSamples * kBallSamples));
      }
    }
  }
}

Image torch_map(const math::Vec3& d) {
  Image map(kEnvWidth, kEnvWidth / 2, 3, 0.0f);
  AreaLight l;
  l.kind = AreaLight::Kind::disc;
  const math::SphericalAngles a = math::angles_from_direction(d);
  l.theta = a.theta;
  l.phi = a.phi;
  l.radius = kTorchRadius;
  const double v = kTorchIrradiance / (2.0 * math::kPi * (1.0 - std::cos(kTorchRadius)));
  l.radiance = {v, v, v};
  add_area_light(map, l);
  return map;
}

}  // namespace

bool free_form_blocked(const math::Vec3& d) {
  const math::SphericalAngles a = math::angles_from_direction(d);
  if (a.theta > 100.0 * kDeg) return true;  // below the table: the ball could not see it
  if (in_phi(a.phi, -150, -105) && a.theta > 40.0 * kDeg) return true;  // cupboard, back left
  if (in_phi(a.phi, 110, 150) && a.theta > 60.0 * kDeg) return true;    // desk, back right
  return false;
}

std::vector<math::Vec3> free_form_directions(int count, std::uint64_t seed) {
  // Grow a jittered Fibonacci sphere until enough of its points are reachable.
  for (int total = count; total < 64 * count + 64; total += std::max(1, count / 16)) {
    Random rng(seed, 0xf0);
    std::vector<math::Vec3> dirs;
    for (int k = 0; k < total && static_cast<int>(dirs.size()) < count; ++k) {
      const double y = 1.0 - (k + 0.5) * 2.0 / total;
      const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
      const double phi = kGoldenAngle * k;
      math::Vec3 d{r * std::sin(phi), y, r * std::cos(phi)};
      // A hand-held light lands a few degrees off any plan.
      d = math::normalize(
          d + 0.06 * math::Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
      if (!free_form_blocked(d)) dirs.push_back(d);
    }
    if (static_cast<int>(dirs.size()) == count) return dirs;
  }
  fail("synth --conditions: cannot place {} free-form lights", count);
}

CaptureSummary write_free_form(const Scene& scene, const CaptureOptions& o,
                               const std::filesystem::path& out) {
  if (o.conditions < 1 || o.conditions > 10000) {
    fail("synth --conditions: expected between 1 and 10000 conditions, found {}", o.conditions);
  }
  const SurfaceBuffer surface = cast_scene(scene);
  // The largest ball (a third of the short side, down to a fifth) that fits a free corner:
  // the light's direction is read from it, and a bigger ball reads it more finely.
  const int margin = std::max(1, std::min(scene.width, scene.height) / 40);
  int side = 0;
  std::optional<detail::PixelRect> square;
  for (int div = 3; div <= 5 && !square; ++div) {
    side = std::max(8, std::min(scene.width, scene.height) / div);
    square = detail::free_corner(surface, side, margin, true);
  }
  if (!square) {
    fail(
        "scene '{}': no free corner of {}x{} pixels for the mirror ball: the object fills the "
        "frame (make camera.width larger)",
        scene.name, side, side);
  }
  const math::Circle circle{square->x + 0.5 * side, square->y + 0.5 * side, 0.5 * side};
  const std::vector<math::Vec3> dirs = free_form_directions(o.conditions, scene.seed);

  // Manual mode: one exposure for every picture, metered once with the light near the camera.
  ExposureSettings settings;
  settings.noise = o.noise;
  settings.encoding = Encoding::gamma22;
  {
    const Image front =
        shade_directional(surface, math::normalize(math::Vec3{0.3, 0.5, 0.8}),
                          {kTorchIrradiance, kTorchIrradiance, kTorchIrradiance}, scene.background);
    settings.shutter =
        shutter_ladder()[static_cast<std::size_t>(program_shutter_index(front, settings, 0.12))]
            .seconds;
  }
  const std::string label =
      shutter_ladder()[static_cast<std::size_t>(nearest_shutter_index(settings.shutter))].label;

  // Near lights (light_distance > 0): the torch is a point light at light_distance from the
  // origin in each direction, of irradiance kTorchIrradiance at that distance, given to the
  // pipeline by position with a geometry plane at the object's mean depth (the ball still shows
  // the light's direction; the pipeline does not read it then).
  const bool near = o.light_distance > 0.0;
  if (near && !(o.light_distance < 1e9))
    fail("synth --light-distance: expected a distance in world units, found {}", o.light_distance);
  const double plane_z = near ? detail::mean_object_depth(surface) : 0.0;
  const math::Vec3 reference{scene.camera.centre_x, scene.camera.centre_y, plane_z};
  std::string conds;
  std::string truth_dirs;
  for (std::size_t c = 0; c < dirs.size(); ++c) {
    const Image map = torch_map(dirs[c]);
    const math::Vec3 position = o.light_distance * dirs[c];
    Image frame;
    if (near) {
      frame = shade_point(scene, surface, position, o.light_distance,
                          {kTorchIrradiance, kTorchIrradiance, kTorchIrradiance}, scene.background);
    } else {
      const EnvLighting env(map, 0.0, "free-form light");
      EnvShadeOptions so;
      so.background = scene.background;
      so.method = EnvMethod::exact;  // the light covers a few dozen pixels: exact is cheap
      frame = shade_env(surface, env, so);
    }
    draw_ball(frame, circle, map, dirs[c]);
    const Image ldr = expose_ldr(frame, settings, scene.seed, 500000 + c);
    const std::string id = fmt::format("light_{:03}", c);
    detail::write_png8(out / "images" / (id + ".png"), ldr);
    conds += fmt::format("  - id: {}\n", id);
    if (c == 0) conds += "    role: reference\n";
    conds +=
        fmt::format("    brackets:\n      - {{image: images/{}.png, shutter: '{}'}}\n", id, label);
    conds += "    aperture: f/8\n    iso: 100\n";
    conds += fmt::format("    probe: {{image: images/{}.png, circle: [{}, {}, {}]}}\n", id,
                         detail::num(circle.cx), detail::num(circle.cy), detail::num(circle.r));
    if (near)
      conds += fmt::format("    lights: [{{position: [{:.9f}, {:.9f}, {:.9f}]}}]\n", position.x,
                           position.y, position.z);
    truth_dirs += fmt::format("{:.9f} {:.9f} {:.9f}\n", dirs[c].x, dirs[c].y, dirs[c].z);
  }
  detail::write_text(out / "truth" / "directions.txt", truth_dirs);
  detail::write_png8(out / "masks" / "object.png", object_mask(surface));
  nlohmann::ordered_json truth;
  truth["kind"] = "free_form";
  truth["directions"] = "truth/directions.txt (one 'x y z' per condition, object toward light)";
  truth["light_radius_deg"] = kTorchRadius / kDeg;
  truth["light_irradiance"] = kTorchIrradiance;
  truth["shutter"] = label;
  truth["ball_circle"] = {circle.cx, circle.cy, circle.r};
  truth["ball_glare"] = {{"sigma_deg", kGlareSigma / kDeg},
                         {"share", kGlareShare},
                         {"table_sigma_deg", kTableSigma / kDeg},
                         {"table_share", kTableShare}};
  // Relit frames are sums of images in linear code units (p/255)^2.2 with all lights of
  // intensity 1: the truth renderer's radiance times the exposure gain times the light's
  // irradiance is in those units.
  // Near lights: the pipeline takes the reference picture's torch as irradiance 1 at the
  // reference point (the plane at the image centre), kTorchIrradiance (D / r_ref)^2 here.
  const double r_ref = math::length(o.light_distance * dirs.front() - reference);
  const double ref_falloff = near ? (o.light_distance / r_ref) * (o.light_distance / r_ref) : 1.0;
  truth["linear_scale"] = exposure_gain(settings) * kTorchIrradiance * ref_falloff;
  if (near) {
    truth["light_distance"] = o.light_distance;
    truth["note"] =
        "near lights: condition c's torch is a point light at light_distance * directions[c] "
        "of irradiance light_irradiance at that distance";
  }
  artifacts::write_truth_record(out / "truth" / "free_form.json", truth);
  const std::string scene_path = detail::write_truth_scene(scene, out);

  std::string y = detail::schema_comment(out);
  y += "# Synthetic free-form capture written by `relight-pipeline synth --kind free_form`\n";
  y += "# (thesis 6.1): one LDR picture per position of a hand-held light, mirror ball in frame.\n";
  y += fmt::format("capture: {}_free_form\n", scene.name);
  y += fmt::format(
      "description: \"Scene '{}' lit by a small hand-held light from {} directions (none from "
      "below, two sectors blocked), gamma 2.2 8-bit, {}x{} pixels.\"\n",
      scene.name, dirs.size(), scene.width, scene.height);
  y += "camera:\n  response: gamma\n  gamma: 2.2\n";
  y += "object_mask: masks/object.png\n";
  if (near) y += "geometry: " + detail::near_plane_geometry_yaml(scene, plane_z) + "\n";
  y += "conditions:\n" + conds;
  y += fmt::format("ground_truth:\n  scene: {}\n", scene_path);
  detail::write_text(out / "capture.yaml", y);
  return {out / "capture.yaml", static_cast<int>(dirs.size()) + 1,
          fmt::format("free_form: {} pictures of {}x{}, ball at [{}, {}, {}]", dirs.size(),
                      scene.width, scene.height, circle.cx, circle.cy, circle.r)};
}

}  // namespace relight::synth
