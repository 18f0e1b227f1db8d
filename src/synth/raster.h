#pragma once
/// Ray casting of a scene through the orthographic camera: for every pixel, the nearest
/// surface point (largest z, as the camera looks along -z), its normal and its material.
/// The result is everything shading needs, so a scene is ray-cast once per capture and shaded
/// under as many lights as wanted.
#include <vector>

#include "math/image.h"
#include "synth/scene.h"

namespace relight::synth {

/// Per-pixel surface data of a scene (W x H, row-major, top row first).
struct SurfaceBuffer {
  int width = 0;
  int height = 0;
  std::vector<int> object;        ///< index into Scene::objects, -1 where the ray misses
  std::vector<float> normal;      ///< 3 per pixel: unit world normal (0 where missed)
  std::vector<float> depth;       ///< world z of the surface point (0 where missed)
  std::vector<float> albedo;      ///< 3 per pixel: diffuse albedo (linear)
  std::vector<float> specular;    ///< 3 per pixel: specular albedo (linear)
  std::vector<int> lobe;          ///< index into `exponents` (-1 where missed)
  std::vector<double> exponents;  ///< distinct Phong exponents of the objects, in object order

  std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
  /// True when pixel p (row-major index) sees an object.
  bool hit(std::size_t p) const { return object[p] >= 0; }
};

/// World (x, y) of the centre of pixel (i, j) of `scene`'s camera (y up, top row j = 0).
void pixel_world_xy(const Scene& scene, double i, double j, double& x, double& y);

/// Continuous pixel coordinates (x right, y down, pixel units) of world (x, y).
void world_to_pixel(const Scene& scene, double wx, double wy, double& px, double& py);

/// Casts one ray per pixel centre (no anti-aliasing, so the mask is exact) and fills the
/// buffer. Never fails for a scene that passed check_scene.
SurfaceBuffer cast_scene(const Scene& scene);

/// The object mask: 1-channel, 1 where a ray hits an object, 0 elsewhere.
Image object_mask(const SurfaceBuffer& surface);

}  // namespace relight::synth
