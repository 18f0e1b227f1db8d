#pragma once
/// The background behind the object (thesis 4.2.5): pixels outside the object mask show the
/// (rotated) env map, ray-traced through a virtual pinhole camera.
///
/// Camera. The relit object itself follows DESIGN's orthographic camera (at +z, looking along
/// -z), but an orthographic camera sees one single env direction (-z) behind every pixel: a
/// flat colour, which is not what a user expects. So the background is rendered as the thesis
/// does, with a pinhole at the same place looking along -z: pixel (x, y) (centre x + 0.5,
/// y + 0.5, top row 0) sees the direction
///     d = normalise(((x + 0.5) - W / 2) s, (H / 2 - (y + 0.5)) s, -1),  s = 2 tan(fov / 2) / W
/// with square pixels and a horizontal field of view `fov`. The thesis's mapping (image scaled
/// to [-0.5, 0.5]^2 at focal length 1) is fov = 2 atan(1/2) = 53.13 degrees, the default.
/// The env map rotated by a shows L(rotate_y(d, -a)), consistent with L_a(theta, phi) =
/// L(theta, phi - a).
///
/// All rotations at one lookup per pixel (issue 16): a rotation about y only shifts phi, so the
/// lat-long column of every pixel's direction moves by -a W / 2 pi while its row stays. The
/// `background` stage computes, once per env map size and camera (fov, frame size), each
/// pixel's tap position in the map at rotation 0 (BackgroundTable); every frame of every
/// capture with that camera then costs one bilinear lookup per background pixel
/// (background_at_rotation). The table's key holds no capture input, so captures share it.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "math/image.h"
#include "math/vec.h"
#include "stages/stage.h"

namespace relight::stages {

/// The thesis's field of view, degrees (2 atan(1/2)).
inline constexpr double kThesisBackgroundFovDeg = 53.13010235415598;

/// The direction (unit, world frame, pointing away from the camera into the scene) seen by
/// pixel (x, y) of a W x H image through the background pinhole of horizontal field of view
/// `fov_deg` (degrees, in (0, 180); asserted).
math::Vec3 background_direction(double x, double y, int width, int height, double fov_deg);

/// The background image (W x H, RGB, linear) of `envmap` (lat-long RGB) rotated by
/// `angle_deg` degrees, bilinearly sampled.
Image render_background(const Image& envmap, double angle_deg, int width, int height,
                        double fov_deg);

/// Where each pixel of a width x height frame samples an env_width x env_height lat-long map
/// at rotation 0, as sample_latlong_at's bilinear tap positions: x = u - 0.5 wrapped into
/// [0, env_width), y = v - 0.5 clamped into [0, env_height - 1] (u, v the pixel's direction's
/// continuous coordinates). Interleaved per pixel: xy[2 q] = x, xy[2 q + 1] = y, q = y W + x.
struct BackgroundTable {
  int width = 0;
  int height = 0;
  int env_width = 0;
  int env_height = 0;
  std::vector<float> xy;
};

/// The table of the background pinhole of `fov_deg` (as background_direction) for frames of
/// width x height and a map of env_width x env_height.
BackgroundTable background_table(int width, int height, double fov_deg, int env_width,
                                 int env_height);

/// The background of frame rotation `angle_deg` from `table` (whose env size must be the
/// map's, asserted), times `scale`, into `out` (3 floats per pixel, interleaved), only at
/// pixels whose `mask` value (1 per pixel, or nullptr: every pixel) is below 1; other pixels
/// are left as they are. Equal to render_background (times scale) up to float rounding.
void background_at_rotation(const BackgroundTable& table, const Image& envmap, double angle_deg,
                            float scale, const float* mask, float* out);

/// Writes `table` into folder `dir`: xy.rla (array blob, f32, shape [height, width, 2]) and
/// table.json ({"env_width", "env_height"}). Throws UserError naming the file on failure.
void write_background_table(const std::filesystem::path& dir, const BackgroundTable& table);

/// Reads a table written by write_background_table. Throws UserError naming the file when it is
/// not one.
BackgroundTable read_background_table(const std::filesystem::path& dir);

/// Composites `relit` over `background` through `object_mask` (1 channel, same size, 1 =
/// object, 0 = background, fractions blend: out = m relit + (1 - m) background). Sizes must
/// match (asserted).
Image composite_background(const Image& relit, const Image& background, const Image& object_mask);

/// An object mask image (grey, RGB or RGBA; white/non-zero = object as the capture manifest
/// says) reduced to one channel in [0, 1]. Throws UserError naming `source` when its size is
/// not width x height.
Image object_mask_from_image(const Image& mask, int width, int height, const std::string& source);

/// Stage `background`. Input: "envmap" (the working-resolution lat-long map: only its size is
/// used). Params: fov_deg (default 53.13, the thesis's), width and height (the frames' size,
/// the capture's at render.image_scale; the planner reads it from the object mask's header).
/// Output: "table" (folder table/, write_background_table). The `frames` stage composites
/// with it (frames.h).
void run_background(const StageIO& io);

}  // namespace relight::stages
