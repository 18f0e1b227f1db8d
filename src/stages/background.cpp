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

BackgroundTable background_table(int width, int height, double fov_deg, int env_width,
                                 int env_height) {
  BackgroundTable t;
  t.width = width;
  t.height = height;
  t.env_width = env_width;
  t.env_height = env_height;
  t.xy.resize(static_cast<std::size_t>(width) * height * 2);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const math::LatLongCoord c = math::latlong_coord_from_direction(
          background_direction(x, y, width, height, fov_deg), env_width, env_height);
      double u = std::fmod(c.u - 0.5, static_cast<double>(env_width));
      if (u < 0) u += env_width;
      if (u >= env_width) u = 0;
      const double v = std::clamp(c.v - 0.5, 0.0, static_cast<double>(env_height - 1));
      const std::size_t q = static_cast<std::size_t>(y) * width + x;
      t.xy[2 * q] = static_cast<float>(u);
      t.xy[2 * q + 1] = static_cast<float>(v);
    }
  return t;
}

void background_at_rotation(const BackgroundTable& table, const Image& envmap, double angle_deg,
                            float scale, const float* mask, float* out) {
  assert(envmap.width == table.env_width && envmap.height == table.env_height);
  assert(envmap.channels == 3);
  const int ew = table.env_width, eh = table.env_height;
  // Rotating by a moves every direction's u by -a W / 2 pi: the tap moves by the same.
  double shift = std::fmod(-angle_deg / 360.0 * ew, static_cast<double>(ew));
  if (shift < 0) shift += ew;
  const float s = static_cast<float>(shift);
  const float fw = static_cast<float>(ew);
  const float* env = envmap.data.data();
  const std::size_t n = static_cast<std::size_t>(table.width) * table.height;
  for (std::size_t q = 0; q < n; ++q) {
    if (mask != nullptr && mask[q] >= 1.0f) continue;
    float x = table.xy[2 * q] + s;
    if (x >= fw) x -= fw;
    int i0 = static_cast<int>(x);
    if (i0 >= ew) i0 = ew - 1;
    const float fx = x - static_cast<float>(i0);
    const int i1 = i0 + 1 == ew ? 0 : i0 + 1;
    const float y = table.xy[2 * q + 1];
    const int j0 = std::min(static_cast<int>(y), eh - 1);
    const int j1 = std::min(j0 + 1, eh - 1);
    const float fy = y - static_cast<float>(j0);
    const float* p00 = env + (static_cast<std::size_t>(j0) * ew + i0) * 3;
    const float* p10 = env + (static_cast<std::size_t>(j0) * ew + i1) * 3;
    const float* p01 = env + (static_cast<std::size_t>(j1) * ew + i0) * 3;
    const float* p11 = env + (static_cast<std::size_t>(j1) * ew + i1) * 3;
    const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy,
                w11 = fx * fy;
    for (int c = 0; c < 3; ++c)
      out[q * 3 + c] = scale * (w00 * p00[c] + w10 * p10[c] + w01 * p01[c] + w11 * p11[c]);
  }
}

void write_background_table(const std::filesystem::path& dir, const BackgroundTable& table) {
  std::filesystem::create_directories(dir);
  io::ArrayHeader h;
  h.dtype = io::DType::f32;
  h.shape = {static_cast<std::uint64_t>(table.height), static_cast<std::uint64_t>(table.width), 2};
  io::write_array(dir / "xy.rla", h, table.xy.data());
  write_file_atomic(dir / "table.json",
                    nlohmann::json{{"env_width", table.env_width},
                                   {"env_height", table.env_height}}
                        .dump(1));
}

BackgroundTable read_background_table(const std::filesystem::path& dir) {
  const auto json_path = dir / "table.json";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(json_path));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not a background table index: {}", json_path.string(), e.what());
  }
  BackgroundTable t;
  if (!j.contains("env_width") || !j["env_width"].is_number_integer() ||
      !j.contains("env_height") || !j["env_height"].is_number_integer())
    fail("{}: expected integer env_width and env_height", json_path.string());
  t.env_width = j["env_width"].get<int>();
  t.env_height = j["env_height"].get<int>();
  const io::MappedArray a(dir / "xy.rla");
  if (a.shape().size() != 3 || a.shape()[2] != 2 || t.env_width < 1 || t.env_height < 1)
    fail("{}: not a background table (expected shape [height, width, 2])",
         (dir / "xy.rla").string());
  t.height = static_cast<int>(a.shape()[0]);
  t.width = static_cast<int>(a.shape()[1]);
  const float* p = a.f32();
  t.xy.assign(p, p + a.element_count());
  for (std::size_t q = 0; q < t.xy.size(); q += 2)
    if (!(t.xy[q] >= 0 && t.xy[q] < t.env_width && t.xy[q + 1] >= 0 &&
          t.xy[q + 1] <= t.env_height - 1))
      fail("{}: tap {} lies outside the {}x{} map", (dir / "xy.rla").string(), q / 2, t.env_width,
           t.env_height);
  return t;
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
    {"envmap", Arity::one, ArtifactType::envmap},
};
constexpr OutputDecl kBackgroundOutputs[] = {
    {"table", "table/", ArtifactType::background_table},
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
    {.name = "width",
     .type = ParamType::integer,
     .default_json = R"(1)",
     .lo = 1,
     .hi = 1 << 20,
     .doc = "Width of the frames (the capture's at render.image_scale), pixels."},
    {.name = "height",
     .type = ParamType::integer,
     .default_json = R"(1)",
     .lo = 1,
     .hi = 1 << 20,
     .doc = "Height of the frames, pixels."},
};
}  // namespace

RELIGHT_STAGE_KIND(background) = {
    "background", 3, kBackgroundInputs, kBackgroundOutputs, kBackgroundParams, run_background};

void run_background(const StageIO& io) {
  ParamReader p(relight_stage_kind_background, io.params);
  const double fov = p.number("fov_deg");
  const int width = p.integer("width"), height = p.integer("height");
  p.finish();
  const io::ImageInfo env = io::read_image_info(io.input("envmap"));
  write_background_table(io.output("table"),
                         background_table(width, height, fov, env.width, env.height));
}

}  // namespace relight::stages
