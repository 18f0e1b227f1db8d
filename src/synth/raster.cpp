#include "synth/raster.h"

#include <algorithm>
#include <cmath>

namespace relight::synth {

void pixel_world_xy(const Scene& scene, double i, double j, double& x, double& y) {
  const double w = scene.camera.width;
  const double h = scene.view_height();
  x = scene.camera.centre_x - 0.5 * w + (i + 0.5) * w / scene.width;
  y = scene.camera.centre_y + 0.5 * h - (j + 0.5) * h / scene.height;
}

void world_to_pixel(const Scene& scene, double wx, double wy, double& px, double& py) {
  const double w = scene.camera.width;
  const double h = scene.view_height();
  px = (wx - (scene.camera.centre_x - 0.5 * w)) * scene.width / w;
  py = ((scene.camera.centre_y + 0.5 * h) - wy) * scene.height / h;
}

SurfaceBuffer cast_scene(const Scene& scene) {
  SurfaceBuffer s;
  s.width = scene.width;
  s.height = scene.height;
  const std::size_t n = s.pixel_count();
  s.object.assign(n, -1);
  s.lobe.assign(n, -1);
  s.normal.assign(3 * n, 0.0f);
  s.depth.assign(n, 0.0f);
  s.albedo.assign(3 * n, 0.0f);
  s.specular.assign(3 * n, 0.0f);
  std::vector<int> lobe_of(scene.objects.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const double e = scene.objects[k].specular.exponent();
    auto it = std::find(s.exponents.begin(), s.exponents.end(), e);
    if (it == s.exponents.end()) {
      s.exponents.push_back(e);
      it = s.exponents.end() - 1;
    }
    lobe_of[k] = static_cast<int>(it - s.exponents.begin());
  }
  for (int j = 0; j < s.height; ++j) {
    for (int i = 0; i < s.width; ++i) {
      double x = 0, y = 0;
      pixel_world_xy(scene, i, j, x, y);
      int best = -1;
      double best_z = -HUGE_VAL;
      for (std::size_t k = 0; k < scene.objects.size(); ++k) {
        const SceneObject& o = scene.objects[k];
        const double qx = (x - o.centre.x) / o.radii.x;
        const double qy = (y - o.centre.y) / o.radii.y;
        const double r2 = qx * qx + qy * qy;
        if (r2 > 1.0) continue;
        // The front intersection of the ray along -z with the ellipsoid.
        const double z = o.centre.z + o.radii.z * std::sqrt(1.0 - r2);
        if (z > best_z) {
          best_z = z;
          best = static_cast<int>(k);
        }
      }
      if (best < 0) continue;
      const SceneObject& o = scene.objects[static_cast<std::size_t>(best)];
      const math::Vec3 p{x, y, best_z};
      const math::Vec3 nrm =
          math::normalize(math::Vec3{(p.x - o.centre.x) / (o.radii.x * o.radii.x),
                                     (p.y - o.centre.y) / (o.radii.y * o.radii.y),
                                     (p.z - o.centre.z) / (o.radii.z * o.radii.z)});
      const Rgb a = albedo_at(o, scene.seed, p);
      const std::size_t idx = static_cast<std::size_t>(j) * s.width + i;
      s.object[idx] = best;
      s.lobe[idx] = lobe_of[static_cast<std::size_t>(best)];
      s.depth[idx] = static_cast<float>(best_z);
      float* nn = &s.normal[3 * idx];
      nn[0] = static_cast<float>(nrm.x);
      nn[1] = static_cast<float>(nrm.y);
      nn[2] = static_cast<float>(nrm.z);
      float* aa = &s.albedo[3 * idx];
      aa[0] = static_cast<float>(a.x);
      aa[1] = static_cast<float>(a.y);
      aa[2] = static_cast<float>(a.z);
      float* ss = &s.specular[3 * idx];
      ss[0] = static_cast<float>(o.specular.colour.x);
      ss[1] = static_cast<float>(o.specular.colour.y);
      ss[2] = static_cast<float>(o.specular.colour.z);
    }
  }
  return s;
}

Image object_mask(const SurfaceBuffer& surface) {
  Image m(surface.width, surface.height, 1, 0.0f);
  for (std::size_t p = 0; p < surface.pixel_count(); ++p) m.data[p] = surface.hit(p) ? 1.0f : 0.0f;
  return m;
}

}  // namespace relight::synth
