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

/// Composites `relit` over `background` through `object_mask` (1 channel, same size, 1 =
/// object, 0 = background, fractions blend: out = m relit + (1 - m) background). Sizes must
/// match (asserted).
Image composite_background(const Image& relit, const Image& background, const Image& object_mask);

/// An object mask image (grey, RGB or RGBA; white/non-zero = object as the capture manifest
/// says) reduced to one channel in [0, 1]. Throws UserError naming `source` when its size is
/// not width x height.
Image object_mask_from_image(const Image& mask, int width, int height, const std::string& source);

/// Stage `background`. Inputs: "relit" (a relit/ folder of NNNN.exr + frames.json), "envmap"
/// (working-resolution lat-long map), "mask" (the capture's object mask). Params: fov_deg
/// (default 53.13, the thesis's), image_scale (default 1: the frames' image scale, the mask is
/// reduced to it as the stack's was, stages/image_scale.h). The env map behind frame k is multiplied by the frame's
/// scale (read_frame_scales), so object and background are in the same units in every frame
/// whatever the normalisation and exposure. Output: "frames/" with NNNN.exr (float) and
/// frames.json.
void run_background(const StageIO& io);

}  // namespace relight::stages
