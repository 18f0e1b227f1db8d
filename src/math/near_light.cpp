#include "math/near_light.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace relight::math {

namespace {
bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

std::string near_geometry_problem(const NearGeometry& g) {
  if (!(g.view_width > 0.0) || !std::isfinite(g.view_width))
    return fmt::format("view_width must be a positive number of world units, found {}",
                       g.view_width);
  if (!std::isfinite(g.centre_x) || !std::isfinite(g.centre_y) || !finite(g.point) ||
      !finite(g.normal))
    return "every value must be finite";
  if (g.box) {
    const Box& b = *g.box;
    if (!finite(b.min) || !finite(b.max)) return "every value must be finite";
    if (!(b.min.x < b.max.x && b.min.y < b.max.y && b.min.z < b.max.z))
      return fmt::format(
          "box.min must be below box.max on every axis, found min [{}, {}, {}], max [{}, {}, {}]",
          b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z);
    return "";
  }
  const double l = length(g.normal);
  if (!(l > 0.0)) return "plane.normal must not be the zero vector";
  if (std::abs(g.normal.z / l) < 1e-6)
    return "plane.normal is parallel to the image plane (the camera sees the plane edge-on); "
           "its z must not be 0";
  return "";
}

Vec3 plane_point(const NearGeometry& g, double x, double y) {
  const Vec3& n = g.normal;
  const double z = g.point.z - (n.x * (x - g.point.x) + n.y * (y - g.point.y)) / n.z;
  return {x, y, z};
}

Vec3 object_point(const NearGeometry& g, double x, double y) {
  if (!g.box) return plane_point(g, x, y);
  const Box& b = *g.box;
  // The camera is at +z: start the ray above the box, travelling along -z.
  const double top = b.max.z + 1.0 + std::abs(b.max.z);
  if (const auto t = ray_box_entry({x, y, top}, {0.0, 0.0, -1.0}, b)) return {x, y, top - *t};
  return {x, y, 0.5 * (b.min.z + b.max.z)};
}

Vec3 surface_point(const NearGeometry& g, int width, int height, double i, double j) {
  const double s = g.view_width / width;
  return object_point(g, g.centre_x + (i + 0.5 - 0.5 * width) * s,
                      g.centre_y + (0.5 * height - j - 0.5) * s);
}

Vec3 reference_point(const NearGeometry& g) { return object_point(g, g.centre_x, g.centre_y); }

NearSample near_sample(const Vec3& light, double reference_distance, const Vec3& fallback,
                       const Vec3& x) {
  const Vec3 d = light - x;
  const double r = length(d);
  const double r_min = kMinDistanceFraction * reference_distance;
  NearSample s;
  s.direction = r > 0.0 ? (1.0 / r) * d : fallback;
  const double q = reference_distance / std::max(r, r_min);
  s.gain = q * q;
  return s;
}

std::string near_reference(NearLights& near) {
  const Vec3 ref = reference_point(near.geometry);
  near.reference_directions.clear();
  near.reference_distances.clear();
  for (std::size_t i = 0; i < near.positions.size(); ++i) {
    const Vec3 d = near.positions[i] - ref;
    const double r = length(d);
    const double scale = std::max({1.0, length(near.positions[i]), length(ref)});
    if (!(r > 1e-12 * scale) || !std::isfinite(r))
      return fmt::format(
          "light {} is at the reference point ({}, {}, {}), the surface point at the image "
          "centre: its direction is undefined",
          i, ref.x, ref.y, ref.z);
    near.reference_directions.push_back((1.0 / r) * d);
    near.reference_distances.push_back(r);
  }
  return "";
}

void near_samples_at_pixel(const NearLights& near, int width, int height, int i, int j,
                           std::vector<Vec3>& dirs, std::vector<double>& gains) {
  const std::size_t n = near.positions.size();
  dirs.resize(n);
  gains.resize(n);
  const Vec3 x = surface_point(near.geometry, width, height, i, j);
  for (std::size_t k = 0; k < n; ++k) {
    const NearSample s = near_sample(near.positions[k], near.reference_distances[k],
                                     near.reference_directions[k], x);
    dirs[k] = s.direction;
    gains[k] = s.gain;
  }
}

}  // namespace relight::math
