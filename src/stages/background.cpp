#include "stages/background.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>

#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stages/image_scale.h"
#include "stages/params.h"
#include "stages/shared_params.h"

namespace relight::stages {

using artifacts::FrameSet;
using artifacts::read_frame_scales;
using artifacts::read_frame_set;
using artifacts::write_frame_set_index;

math::Vec3 background_direction(double x, double y, int width, int height, double fov_deg) {
  assert(fov_deg > 0 && fov_deg < 180);
  const double s = 2.0 * std::tan(fov_deg * math::kPi / 360.0) / width;
  return math::normalize({(x + 0.5 - width / 2.0) * s, (height / 2.0 - (y + 0.5)) * s, -1.0});
}

Image render_background(const Image& envmap, double angle_deg, int width, int height,
                        double fov_deg) {
  assert(envmap.channels == 3);
  Image out(width, height, 3);
  const double a = angle_deg * math::kPi / 180.0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const math::Vec3 d = math::rotate_y(background_direction(x, y, width, height, fov_deg), -a);
      math::sample_latlong(envmap, d, out.pixel(x, y));
    }
  return out;
}

Image composite_background(const Image& relit, const Image& background, const Image& object_mask) {
  assert(relit.same_size(background) && relit.same_size(object_mask));
  assert(relit.channels == 3 && background.channels == 3 && object_mask.channels == 1);
  Image out = relit;
  for (std::size_t q = 0; q < relit.pixel_count(); ++q) {
    const float m = object_mask.data[q];
    for (int c = 0; c < 3; ++c)
      out.data[q * 3 + c] = m * relit.data[q * 3 + c] + (1.0f - m) * background.data[q * 3 + c];
  }
  return out;
}

Image object_mask_from_image(const Image& mask, int width, int height, const std::string& source) {
  if (mask.width != width || mask.height != height)
    fail("{}: the object mask is {}x{}, but the light-stage images are {}x{}", source, mask.width,
         mask.height, width, height);
  Image m(width, height, 1);
  const int colour = std::min(mask.channels, 3);
  for (std::size_t q = 0; q < m.pixel_count(); ++q) {
    float s = 0;
    for (int c = 0; c < colour; ++c) s += mask.data[q * mask.channels + c];
    m.data[q] = std::clamp(s / static_cast<float>(colour), 0.0f, 1.0f);
  }
  return m;
}

namespace {
constexpr SlotDecl kBackgroundInputs[] = {
    {"relit", Arity::one, ArtifactType::frames},
    {"envmap", Arity::one, ArtifactType::envmap},
    {"mask", Arity::one, ArtifactType::image},
};
constexpr OutputDecl kBackgroundOutputs[] = {
    {"frames", "frames/", ArtifactType::frames},
};
constexpr ParamDecl kBackgroundParams[] = {
    {.name = "enabled",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .user = true,
     .doc = "Composite the env map behind the object.",
     .planner = true},
    {.name = "fov_deg",
     .type = ParamType::number,
     .default_json = R"(53.13010235415598)",
     .lo = 0.0,
     .hi = 180.0,
     .lo_open = true,
     .hi_open = true,
     .user = true,
     .doc = "Horizontal field of view of the background's pinhole, degrees."},
    kImageScaleParam,
};
}  // namespace

RELIGHT_STAGE_KIND(background) = {
    "background", 3, kBackgroundInputs, kBackgroundOutputs, kBackgroundParams, run_background};

void run_background(const StageIO& io) {
  ParamReader p(relight_stage_kind_background, io.params);
  const double fov = p.number("fov_deg");
  const double image_scale = image_scale_param(p);
  p.finish();
  const FrameSet in = read_frame_set(io.input("relit"));
  const Image env = io::read_image(io.input("envmap"));
  if (env.channels != 3)
    fail("{}: expected an RGB env map, found {} channels", io.input("envmap").string(),
         env.channels);
  const auto dir = io.output("frames");
  std::filesystem::create_directories(dir);
  const std::vector<double> scale = read_frame_scales(io.input("relit"), in.files.size());
  Image mask;
  for (std::size_t k = 0; k < in.files.size(); ++k) {
    const Image relit = io::read_image(in.files[k]);
    if (mask.empty())
      mask = working_object_mask(io.input("mask"), relit.width, relit.height, image_scale,
                                 "relit frames");
    if (!relit.same_size(mask))
      fail("{}: frame is {}x{}, expected {}x{}", in.files[k].string(), relit.width, relit.height,
           mask.width, mask.height);
    Image bg = render_background(env, in.angles_deg[k], relit.width, relit.height, fov);
    const float f = static_cast<float>(scale[k]);
    for (float& v : bg.data) v *= f;
    io::write_image(dir / in.files[k].filename(), composite_background(relit, bg, mask));
    io.report(static_cast<double>(k + 1) / in.files.size(),
              fmt::format("frame {}/{}", k + 1, in.files.size()));
  }
  write_frame_set_index(dir, in.angles_deg, scale);  // the scales pass through
}

}  // namespace relight::stages
