// The light_stage capture kind: one 8-bit gamma-2.2 image per directional light (thesis 4.1).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "artifacts/truth_record.h"
#include "base/error.h"
#include "math/sphere.h"
#include "synth/capture_util.h"
#include "synth/captures.h"
#include "base/parallel.h"
#include "synth/random.h"
#include "synth/shading.h"

namespace relight::synth {
namespace {

constexpr double kGoldenAngle = 2.399963229728653;  // pi (3 - sqrt 5)

// The brightest value (99.5th percentile of the largest channel over object pixels).
double bright_value(const Image& img, const SurfaceBuffer& s) {
  std::vector<float> v;
  for (std::size_t p = 0; p < s.pixel_count(); ++p) {
    if (!s.hit(p)) continue;
    v.push_back(std::max({img.data[3 * p], img.data[3 * p + 1], img.data[3 * p + 2]}));
  }
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(0.995 * v.size()));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::vector<math::Vec3> light_stage_directions(int n, std::uint64_t seed) {
  std::vector<math::Vec3> dirs;
  const int upper = static_cast<int>(std::lround(2.0 * n / 3.0));
  const int lower = n - upper;
  Random rng(seed, 0x15);
  const double offset = rng.uniform(0.0, 2.0 * math::kPi);
  auto spiral = [&](int count, double y_top, double y_bottom) {
    for (int k = 0; k < count; ++k) {
      const double y = y_top + (y_bottom - y_top) * (k + 0.5) / count;
      const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
      const double phi = offset + kGoldenAngle * k;
      dirs.push_back(math::Vec3{r * std::sin(phi), y, r * std::cos(phi)});
    }
  };
  spiral(upper, 1.0, 0.0);
  spiral(lower, 0.0, -1.0);
  return dirs;
}

CaptureSummary write_light_stage(const Scene& scene, const CaptureOptions& o,
                                 const std::filesystem::path& out) {
  if (o.lights < 1 || o.lights > 100000) {
    fail("synth --lights: expected a number of lights between 1 and 100000, found {}", o.lights);
  }
  const int n = o.lights;
  const std::vector<math::Vec3> dirs = light_stage_directions(n, scene.seed);
  const bool near = o.light_distance > 0.0;
  if (near && !(o.light_distance < 1e9))
    fail("synth --light-distance: expected a distance in world units, found {}", o.light_distance);
  std::vector<Rgb> intensity;
  Random rng(scene.seed, 0x1a);
  for (int i = 0; i < n; ++i) {
    const double base = rng.uniform(0.9, 1.1);
    intensity.push_back(Rgb{base * rng.uniform(0.97, 1.03), base * rng.uniform(0.97, 1.03),
                            base * rng.uniform(0.97, 1.03)});
  }

  // Exposure: a low-resolution pass finds the brightest light image, which is then mapped to
  // code 255 at its 99.5th percentile, so only the sharpest highlights clip.
  Scene low = scene;
  const int factor = std::max(1, std::min(scene.width, scene.height) / 64);
  low.width = std::max(1, scene.width / factor);
  low.height = std::max(1, scene.height / factor);
  const SurfaceBuffer low_surface = cast_scene(low);
  const SurfaceBuffer surface = cast_scene(scene);
  // Near lights: point lights at light_distance from the origin, intensity[i] being their
  // irradiance at the origin's distance. The geometry plane (math/near_light.h) is z = the
  // mean depth of the object's pixels; the intensities file holds the irradiance at its
  // reference point (the plane at the image centre), as the pipeline reads it.
  const double plane_z = near ? detail::mean_object_depth(surface) : 0.0;
  const math::Vec3 reference{scene.camera.centre_x, scene.camera.centre_y, plane_z};
  std::vector<math::Vec3> positions;
  for (int i = 0; i < n; ++i) positions.push_back(o.light_distance * dirs[i]);
  auto shade = [&](const SurfaceBuffer& s, const Scene& sc, int i, const Rgb& background) {
    return near ? shade_point(sc, s, positions[static_cast<std::size_t>(i)], o.light_distance,
                              intensity[static_cast<std::size_t>(i)], background)
                : shade_directional(s, dirs[static_cast<std::size_t>(i)],
                                    intensity[static_cast<std::size_t>(i)], background);
  };
  double peak = 0.0;
  for (int i = 0; i < n; ++i)
    peak = std::max(peak, bright_value(shade(low_surface, low, i, {}), low_surface));
  const double scale = peak > 0.0 ? 1.0 / peak : 1.0;

  parallel_for(static_cast<std::size_t>(n), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      Image img = shade(surface, scene, static_cast<int>(i), scene.background);
      for (float& v : img.data) {
        const double s = std::clamp(v * scale, 0.0, 1.0);
        v = static_cast<float>(std::round(std::pow(s, 1.0 / 2.2) * 255.0) / 255.0);
      }
      detail::write_png8(out / "images" / fmt::format("light_{}.png", i), img);
    }
  });

  std::string directions = fmt::format("{}\n", n);
  std::string intensities;
  for (int i = 0; i < n; ++i) {
    // The public light-stage files point from the light toward the object.
    Rgb e = intensity[i];
    if (near) {
      const auto& q = positions[static_cast<std::size_t>(i)];
      directions += fmt::format("{:.9f} {:.9f} {:.9f}\n", q.x, q.y, q.z);
      const double r = math::length(q - reference);
      e = (o.light_distance / r) * (o.light_distance / r) * e;
    } else {
      directions += fmt::format("{:.9f} {:.9f} {:.9f}\n", -dirs[i].x, -dirs[i].y, -dirs[i].z);
    }
    intensities += fmt::format("{:.6f} {:.6f} {:.6f}\n", e.x, e.y, e.z);
  }
  detail::write_text(out / (near ? "light_positions.txt" : "light_directions.txt"), directions);
  detail::write_text(out / "light_intensities.txt", intensities);
  detail::write_png8(out / "masks" / "object.png", object_mask(surface));
  const std::string scene_path = detail::write_truth_scene(scene, out);
  nlohmann::ordered_json truth;
  truth["kind"] = "light_stage";
  truth["lights"] = n;
  truth["linear_scale"] = scale;
  truth["note"] =
      near ? "image code p (0..255) decodes to (p/255)^2.2 = linear_scale * radiance; light i "
             "is a point light at positions[i] with irradiance intensities[i] at the reference "
             "point (the geometry plane at the image centre)"
           : "image code p (0..255) decodes to (p/255)^2.2 = linear_scale * radiance; light i has "
             "irradiance intensities[i] from direction -directions[i]";
  if (near) truth["light_distance"] = o.light_distance;
  artifacts::write_truth_record(out / "truth" / "light_stage.json", truth);

  std::string y = detail::schema_comment(out);
  y += "# Synthetic light-stage capture written by `relight-pipeline synth --kind light_stage`.\n";
  y += fmt::format("capture: {}_light_stage\n", scene.name);
  y += fmt::format(
      "description: \"Scene '{}' under {} {} ({} above the horizon), 8-bit PNG "
      "with gamma 2.2, {}x{} pixels.\"\n",
      scene.name, n,
      near ? fmt::format("point lights at distance {}", o.light_distance) : "directional lights",
      std::lround(2.0 * n / 3.0), scene.width, scene.height);
  y += "object_mask: masks/object.png\n";
  y += "light_stage:\n";
  if (near) {
    y += "  positions: light_positions.txt    # near lights, world units\n";
    y += "  geometry: " + detail::near_plane_geometry_yaml(scene, plane_z) + "\n";
  } else {
    y += "  directions: light_directions.txt\n";
  }
  y += "  intensities: light_intensities.txt\n";
  if (!near) y += "  convention: toward_object\n";
  y += "  pattern: images/light_{i}.png\n";
  y += fmt::format("  count: {}\n", n);
  y += "  gamma: 2.2\n";
  y += "ground_truth:\n";
  y += fmt::format("  scene: {}\n", scene_path);
  detail::write_text(out / "capture.yaml", y);
  return {out / "capture.yaml", n + 1,
          fmt::format("light_stage: {} images of {}x{}", n, scene.width, scene.height)};
}

}  // namespace relight::synth
