// The office_room capture kind: the nine lighting conditions of thesis 5.3.1.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "artifacts/truth_record.h"
#include "base/error.h"
#include "io/dng.h"
#include "math/latlong.h"
#include "math/probe.h"
#include "math/sphere.h"
#include "synth/camera.h"
#include "synth/capture_util.h"
#include "synth/captures.h"
#include "synth/shading.h"

namespace relight::synth {
namespace {

constexpr double kDeg = math::kPi / 180.0;
constexpr double kCardAlbedo = 0.8;   // a white painted wall
constexpr double kHighFreqPad = 3.0;  // degrees around each light (high-frequency masks)
constexpr double kLowFreqPad = 25.0;  // degrees around each light (low-frequency masks)

AreaLight disc(double theta, double phi, double radius, Rgb radiance) {
  AreaLight l;
  l.kind = AreaLight::Kind::disc;
  l.theta = theta * kDeg;
  l.phi = phi * kDeg;
  l.radius = radius * kDeg;
  l.radiance = radiance;
  return l;
}

AreaLight padded(AreaLight l, double pad_deg) {
  const double pad = pad_deg * kDeg;
  if (l.kind == AreaLight::Kind::disc) {
    l.radius += pad;
    return l;
  }
  const double mid = 0.5 * (l.theta0 + l.theta1);
  const double phi_pad = pad / std::max(0.2, std::sin(mid));
  l.theta0 = std::max(0.0, l.theta0 - pad);
  l.theta1 = std::min(math::kPi, l.theta1 + pad);
  l.phi0 -= phi_pad;
  l.phi1 += phi_pad;
  return l;
}

Image mask_of(const std::vector<AreaLight>& lights, double pad, int width) {
  const int height = width / 2;
  Image m(width, height, 1, 0.0f);
  for (const AreaLight& l : lights) {
    const AreaLight p = padded(l, pad);
    for (int j = 0; j < height; ++j) {
      for (int i = 0; i < width; ++i) {
        if (area_light_coverage(p, i, j, width, height, 1) > 0.0) m.at(i, j) = 1.0f;
      }
    }
  }
  return m;
}

// Light centre (theta, phi) in degrees, for the manifest's manual light selections.
void light_centre(const AreaLight& l, double& theta, double& phi) {
  if (l.kind == AreaLight::Kind::disc) {
    theta = l.theta / kDeg;
    phi = l.phi / kDeg;
    return;
  }
  theta = 0.5 * (l.theta0 + l.theta1) / kDeg;
  phi = std::remainder(0.5 * (l.phi0 + l.phi1), 2.0 * math::kPi) / kDeg;
}

/// The DNG of bracket `index` (3 per condition): 12 bits above a black level of 256, a
/// camera-like as-shot neutral, the exposure settings and a capture time 2 s per bracket and a
/// minute per condition apart (as a tripod session would have them).
io::DngOptions raw_options(const ExposureSettings& s, int index) {
  io::DngOptions o;
  o.black = 256;
  o.white = 4095;
  o.as_shot_neutral = {0.55, 1.0, 0.7};
  o.shutter = s.shutter;
  o.aperture = s.aperture;
  o.iso = s.iso;
  const int t = 60 * (index / 3) + 2 * (index % 3);
  o.date_time = fmt::format("2026:01:01 10:{:02}:{:02}", t / 60, t % 60);
  return o;
}

}  // namespace

Rgb office_indirect_radiance(const math::Vec3& d) {
  const double v = 0.4 * (1.0 + 0.4 * d.y + 0.3 * d.x);
  return Rgb{v * 1.0, v * 0.97, v * 0.92};
}

std::vector<OfficeCondition> office_conditions() {
  // Radiances make the reference meter near 1/10 s at f/8, ISO 100 (thesis table 5.2: 1/15).
  const Rgb daylight{144.0, 148.0, 156.0};
  const Rgb daylight_left{104.0, 107.0, 114.0};
  const Rgb orange = 960.0 * Rgb{1.0, 0.6, 0.28};
  const Rgb torch{12000.0, 12000.0, 11700.0};
  std::vector<OfficeCondition> c;
  c.push_back({"right_window_full",
               "Right window fully open (the reference)",
               "reference",
               "right_window_half",
               false,
               {rect_light_deg(45, 100, 65, 120, daylight)}});
  c.push_back({"right_window_half",
               "Right window half open (its bottom half is the light)",
               "normal",
               "",
               false,
               {rect_light_deg(72.5, 100, 65, 120, daylight)}});
  c.push_back({"left_window_full",
               "Left window fully open",
               "normal",
               "left_window_half",
               false,
               {rect_light_deg(50, 98, -112, -78, daylight_left)}});
  c.push_back({"left_window_half",
               "Left window half open (its bottom half is the light)",
               "normal",
               "",
               false,
               {rect_light_deg(74, 98, -112, -78, daylight_left)}});
  c.push_back({"dark_room",
               "Windows closed and no light on: indirect light only",
               "dark_room",
               "",
               false,
               {}});
  c.push_back({"house_front",
               "The two front house lights (orange)",
               "normal",
               "",
               true,
               {disc(28, -35, 5, orange), disc(28, 35, 5, orange)}});
  c.push_back({"house_back",
               "The two back house lights (orange)",
               "normal",
               "",
               true,
               {disc(32, -140, 5, orange), disc(32, 140, 5, orange)}});
  c.push_back({"torch_left",
               "Smartphone torch on the left",
               "normal",
               "",
               false,
               {disc(85, -75, 2.5, torch)}});
  c.push_back({"torch_right",
               "Smartphone torch on the right",
               "normal",
               "",
               false,
               {disc(85, 75, 2.5, torch)}});
  return c;
}

Image office_probe(const OfficeCondition& condition, int width) {
  const int height = width / 2;
  Image map(width, height, 3, 0.0f);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const Rgb v = office_indirect_radiance(math::latlong_pixel_direction(i, j, width, height));
      float* px = map.pixel(i, j);
      px[0] = static_cast<float>(v.x);
      px[1] = static_cast<float>(v.y);
      px[2] = static_cast<float>(v.z);
    }
  }
  for (const AreaLight& l : condition.lights) add_area_light(map, l);
  map.attributes["relight:condition"] = condition.id;
  return map;
}

CaptureSummary write_office_room(const Scene& scene, const CaptureOptions& o,
                                 const std::filesystem::path& out) {
  if (o.probe_width < 8 || o.probe_width % 2 != 0 || o.probe_width > 8192) {
    fail("synth --probe-width: expected an even width between 8 and 8192, found {}", o.probe_width);
  }
  if (o.ball_size < 8 || o.ball_size > 8192) {
    fail("synth --ball-size: expected a size between 8 and 8192 pixels, found {}", o.ball_size);
  }
  if (o.raw && (scene.width % 2 || scene.height % 2))
    fail("synth --raw: Bayer RAW brackets need an even image size, found {}x{} (use --size)",
         scene.width, scene.height);
  const SurfaceBuffer surface = cast_scene(scene);
  const int side = std::max(2, std::min(scene.width, scene.height) / 10);
  const int margin = std::max(1, std::min(scene.width, scene.height) / 40);
  const auto card = detail::free_corner(surface, side, margin, false);
  if (!card) {
    fail(
        "scene '{}': no free corner of {}x{} pixels for the white wall patch: the object fills "
        "the frame (make camera.width larger)",
        scene.name, side, side);
  }
  const std::vector<OfficeCondition> conditions = office_conditions();
  const auto& ladder = shutter_ladder();
  ExposureSettings settings;
  settings.noise = o.noise;
  settings.encoding = Encoding::srgb;
  const float card_normal[3] = {0.0f, 0.0f, 1.0f};

  std::string conds;
  std::string low_masks, high_masks;
  nlohmann::ordered_json truth;
  truth["kind"] = "office_room";
  truth["card_albedo"] = kCardAlbedo;
  truth["sensor"] = o.raw ? "s = L t (ISO/100) (8/N)^2, noise: shot (s/full_well) + read; "
                           "RAW: RGGB Bayer, 12-bit DNG (black 256, white 4095)"
                         : "s = L t (ISO/100) (8/N)^2, noise: shot (s/full_well) + read; sRGB, "
                           "8-bit";
  truth["full_well"] = settings.full_well;
  truth["read_noise"] = settings.read_noise;
  std::vector<Image> high_set, low_set;
  int images = 1;
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    const OfficeCondition& cond = conditions[c];
    const Image probe = office_probe(cond, o.probe_width);
    const EnvLighting env(probe, 0.0, "office probe " + cond.id);
    EnvShadeOptions so;
    so.background = scene.background;
    Image radiance = shade_env(surface, env, so);
    std::vector<float> e;
    std::vector<std::vector<float>> unused;
    integrate_normals(env, card_normal, 1, {}, e, unused);
    for (int y = card->y; y < card->y + card->h; ++y) {
      for (int x = card->x; x < card->x + card->w; ++x) {
        for (int ch = 0; ch < 3; ++ch) {
          radiance.at(x, y, ch) = static_cast<float>(kCardAlbedo / math::kPi * e[ch]);
        }
      }
    }
    detail::write_exr(out / "truth" / "probes" / (cond.id + ".exr"), probe);
    detail::write_exr(out / "truth" / "radiance" / (cond.id + ".exr"), radiance);
    const Image ball = math::ball_from_latlong(probe, o.ball_size);
    detail::write_exr(out / "probes" / (cond.id + "_ball.exr"), ball);
    images += 1;

    // AEB needs two stops of ladder on either side of the metered exposure.
    const int middle = std::clamp(program_shutter_index(radiance, settings), 6,
                                  static_cast<int>(ladder.size()) - 7);
    std::string brackets;
    nlohmann::ordered_json shutters = nlohmann::ordered_json::array();
    for (int b = 0; b < 3; ++b) {
      const int idx = middle + 6 * (b - 1);
      ExposureSettings s = settings;
      s.shutter = ladder[static_cast<std::size_t>(idx)].seconds;
      const std::uint64_t stream = 1000 * (c + 1) + b;
      if (o.raw) {  // the exposure lives in the DNG's metadata only
        const std::string name = fmt::format("images/{}_{}.dng", cond.id, b);
        io::write_dng(out / name, expose_raw(radiance, s, scene.seed, stream),
                      raw_options(s, static_cast<int>(3 * c + b)));
        brackets += fmt::format("      - {{image: {}}}\n", name);
      } else {
        const std::string name = fmt::format("images/{}_{}.png", cond.id, b);
        detail::write_png8(out / name, expose_ldr(radiance, s, scene.seed, stream));
        brackets += fmt::format("      - {{image: {}, shutter: '{}'}}\n", name,
                                ladder[static_cast<std::size_t>(idx)].label);
      }
      ++images;
      shutters.push_back(ladder[static_cast<std::size_t>(idx)].label);
    }
    if (cond.role == "reference") {
      // The pipeline merges every condition in the reference condition's units: sensor value
      // of its first listed bracket per unit radiance (t ISO/100 (8/N)^2). The truth stage
      // multiplies the analytic scene's radiance by this to compare with relit frames.
      ExposureSettings first = settings;
      first.shutter = ladder[static_cast<std::size_t>(middle - 6)].seconds;
      truth["linear_scale"] = exposure_gain(first);
      truth["linear_scale_meaning"] =
          "radiance -> merged image units: the reference condition's first bracket, t ISO/100 "
          "(8/N)^2";
    }
    truth["conditions"][cond.id]["shutters"] = shutters;
    truth["conditions"][cond.id]["probe"] = "truth/probes/" + cond.id + ".exr";
    truth["conditions"][cond.id]["radiance"] = "truth/radiance/" + cond.id + ".exr";

    conds += fmt::format("  - id: {}\n", cond.id);
    conds += fmt::format("    description: {}\n", detail::yaml_quote(cond.description));
    if (cond.role != "normal") conds += fmt::format("    role: {}\n", cond.role);
    if (!cond.overlap_of.empty()) conds += fmt::format("    overlap_of: {}\n", cond.overlap_of);
    if (cond.tinted) conds += "    tinted: true\n";
    conds += "    brackets:\n" + brackets;
    conds += "    aperture: f/8\n    iso: 100\n";
    const double r = 0.5 * o.ball_size;
    conds += fmt::format("    probe: {{image: probes/{}_ball.exr, circle: [{}, {}, {}]}}\n",
                         cond.id, detail::num(r), detail::num(r), detail::num(r));
    if (!cond.lights.empty()) {
      conds += "    lights:\n";
      for (const AreaLight& l : cond.lights) {
        double th = 0, ph = 0;
        light_centre(l, th, ph);
        conds += fmt::format("      - {{theta: {:.4f}, phi: {:.4f}}}\n", th, ph);
      }
    } else {
      // The dark room's light is the indirect wall light: a user picks its brightest direction
      // (the gradient of office_indirect_radiance), so manual Voronoi cells work too.
      const math::SphericalAngles a = math::angles_from_direction(math::Vec3{0.6, 0.8, 0.0});
      conds += fmt::format("    lights:\n      - {{theta: {:.4f}, phi: {:.4f}}}\n", a.theta / kDeg,
                           a.phi / kDeg);
    }
    high_set.push_back(mask_of(cond.lights, kHighFreqPad, o.probe_width));
    low_set.push_back(mask_of(cond.lights, kLowFreqPad, o.probe_width));
  }
  // The dark room's mask is the residual: every direction no other condition's mask covers.
  for (auto* set : {&high_set, &low_set}) {
    for (std::size_t c = 0; c < conditions.size(); ++c) {
      if (conditions[c].role != "dark_room") continue;
      Image& residual = (*set)[c];
      for (std::size_t p = 0; p < residual.data.size(); ++p) {
        bool covered = false;
        for (std::size_t k = 0; k < conditions.size(); ++k) {
          if (k != c && (*set)[k].data[p] > 0.0f) covered = true;
        }
        residual.data[p] = covered ? 0.0f : 1.0f;
      }
    }
  }
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    const std::string& id = conditions[c].id;
    detail::write_png8(out / "masks" / "high" / (id + ".png"), high_set[c]);
    detail::write_png8(out / "masks" / "low" / (id + ".png"), low_set[c]);
    high_masks += fmt::format("    {}: masks/high/{}.png\n", id, id);
    low_masks += fmt::format("    {}: masks/low/{}.png\n", id, id);
    images += 2;
  }
  detail::write_png8(out / "masks" / "object.png", object_mask(surface));
  truth["card_rect"] = {card->x, card->y, card->w, card->h};
  const std::string scene_path = detail::write_truth_scene(scene, out);
  artifacts::write_truth_record(out / "truth" / "office_room.json", truth);

  std::string y = detail::schema_comment(out);
  y += "# Synthetic office-room capture written by `relight-pipeline synth --kind office_room`\n";
  y += "# (thesis 5.3.1): AEB -2/0/+2 stops at Program-mode shutter speeds, mirror-ball probes.\n";
  y += fmt::format("capture: {}_office_room\n", scene.name);
  y += fmt::format(
      "description: \"Scene '{}' under the nine office conditions of thesis 5.3.1, {}x{} "
      "pixels, {} brackets with noise.\"\n",
      scene.name, scene.width, scene.height, o.raw ? "12-bit RAW (DNG)" : "sRGB 8-bit");
  if (o.raw)
    y += "# RAW brackets (12-bit DNGs): read linear, so camera.response is implied (linear).\n";
  else
    y += "camera:\n  response: srgb\n";
  y += "object_mask: masks/object.png\n";
  y += "colour_patches:\n";
  y += fmt::format("  - {{name: white_wall, rect: [{}, {}, {}, {}]}}\n", card->x, card->y, card->w,
                   card->h);
  y += "conditions:\n" + conds;
  y += "mask_sets:\n  low_freq:\n" + low_masks + "  high_freq:\n" + high_masks;
  y += fmt::format("ground_truth:\n  scene: {}\n", scene_path);
  detail::write_text(out / "capture.yaml", y);
  return {out / "capture.yaml", images,
          fmt::format("office_room: 9 conditions x 3 brackets of {}x{}, probes {}x{}", scene.width,
                      scene.height, o.probe_width, o.probe_width / 2)};
}

}  // namespace relight::synth
