#include "synth/truth.h"

#include <fmt/format.h>

#include "math/latlong.h"
#include "math/sphere.h"

namespace relight::synth {

TruthRenderer::TruthRenderer(const Scene& scene, TruthOptions options)
    : scene_(scene), options_(options), surface_(cast_scene(scene)) {}

Image TruthRenderer::render(const Image& envmap, double rotation,
                            const std::string& env_name) const {
  check_envmap(envmap, env_name);
  const bool shrink = options_.max_env_width > 0 && envmap.width > options_.max_env_width;
  Image resized;
  if (shrink) {
    const int w = options_.max_env_width;
    const int h = std::max(1, w * envmap.height / envmap.width);
    resized = math::resample_latlong(envmap, w, h);
  }
  const EnvLighting env(shrink ? resized : envmap, rotation, env_name);
  EnvShadeOptions o;
  o.method = options_.method;
  o.grid_size = options_.grid_size;
  Image out = shade_env(surface_, env, o);
  out.attributes["relight:truth_scene"] = scene_.name;
  out.attributes["relight:truth_rotation_deg"] = fmt::format("{}", rotation * 180.0 / math::kPi);
  out.attributes["relight:truth_method"] =
      options_.method == EnvMethod::grid ? fmt::format("grid {}", options_.grid_size) : "exact";
  out.attributes["relight:truth_env_size"] = fmt::format(
      "{}x{}", shrink ? resized.width : envmap.width, shrink ? resized.height : envmap.height);
  return out;
}

Image truth_image(const Scene& scene, const Image& envmap, double rotation,
                  const TruthOptions& options, const std::string& env_name) {
  return TruthRenderer(scene, options).render(envmap, rotation, env_name);
}

}  // namespace relight::synth
