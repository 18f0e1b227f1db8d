#include "math/probe.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "math/sphere.h"

namespace relight::math {

Circle centred_circle(int width, int height) {
  return {width / 2.0, height / 2.0, std::min(width, height) / 2.0};
}

bool circle_inside_image(const Circle& circle, int width, int height) {
  if (!(circle.r > 0.0) || !std::isfinite(circle.cx) || !std::isfinite(circle.cy) ||
      !std::isfinite(circle.r))
    return false;
  const double slack = 0.5;
  return circle.cx - circle.r >= -slack && circle.cy - circle.r >= -slack &&
         circle.cx + circle.r <= width + slack && circle.cy + circle.r <= height + slack;
}

namespace {

DiskPoint clamp_to_disk(DiskPoint p) {
  const double rho = std::hypot(p.a, p.b);
  if (rho > 1.0) return {p.a / rho, p.b / rho};
  return p;
}

// Bilinear lookup of `image` at continuous coordinates (x, y) (pixel centres at +0.5) that
// reads only pixels whose centres lie inside `circle`, renormalising the weights over them.
// Where no tap is inside (the very rim) it takes the pixel under the point pulled 0.75 px
// toward the centre, whose centre is then inside the disk.
void sample_in_disk(const Image& image, const Circle& circle, double x, double y, float* out) {
  const double r2 = circle.r * circle.r;
  auto inside = [&](int px, int py) {
    if (px < 0 || py < 0 || px >= image.width || py >= image.height) return false;
    const double dx = px + 0.5 - circle.cx;
    const double dy = py + 0.5 - circle.cy;
    return dx * dx + dy * dy <= r2;
  };
  const double fx = x - 0.5;
  const double fy = y - 0.5;
  const int x0 = static_cast<int>(std::floor(fx));
  const int y0 = static_cast<int>(std::floor(fy));
  const double tx = fx - x0;
  const double ty = fy - y0;
  const int ch = image.channels;
  double acc[4] = {0.0, 0.0, 0.0, 0.0};
  double total = 0.0;
  const int xs[2] = {x0, x0 + 1};
  const int ys[2] = {y0, y0 + 1};
  const double wx[2] = {1.0 - tx, tx};
  const double wy[2] = {1.0 - ty, ty};
  for (int b = 0; b < 2; ++b) {
    for (int a = 0; a < 2; ++a) {
      const double w = wx[a] * wy[b];
      if (w <= 0.0 || !inside(xs[a], ys[b])) continue;
      const float* p = image.pixel(xs[a], ys[b]);
      for (int c = 0; c < ch; ++c) acc[c] += w * p[c];
      total += w;
    }
  }
  if (total > 0.0) {
    for (int c = 0; c < ch; ++c) out[c] = static_cast<float>(acc[c] / total);
    return;
  }
  double dx = x - circle.cx;
  double dy = y - circle.cy;
  const double dist = std::hypot(dx, dy);
  const double keep = std::max(circle.r - 0.75, 0.0);
  if (dist > keep && dist > 0.0) {
    dx *= keep / dist;
    dy *= keep / dist;
  }
  const int px = std::clamp(static_cast<int>(std::floor(circle.cx + dx)), 0, image.width - 1);
  const int py = std::clamp(static_cast<int>(std::floor(circle.cy + dy)), 0, image.height - 1);
  const float* p = image.pixel(px, py);
  for (int c = 0; c < ch; ++c) out[c] = p[c];
}

template <typename PointFromDirection>
Image latlong_from_disk(const Image& probe, const Circle& circle, int width,
                        PointFromDirection point_from_direction) {
  assert(width >= 2 && !probe.empty() && probe.channels <= 4);
  const int height = width / 2;
  Image out(width, height, probe.channels);
  out.attributes = probe.attributes;
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const DiskPoint p = point_from_direction(latlong_pixel_direction(i, j, width, height));
      double x = 0.0, y = 0.0;
      image_coord_from_disk(circle, p, x, y);
      sample_in_disk(probe, circle, x, y, out.pixel(i, j));
    }
  }
  return out;
}

template <typename DirectionFromPoint>
Image disk_from_latlong(const Image& map, int size, DirectionFromPoint direction_from_point) {
  assert(size >= 1 && !map.empty());
  Image out(size, size, map.channels);
  out.attributes = map.attributes;
  const Circle circle = centred_circle(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const DiskPoint p = disk_from_image_coord(circle, x + 0.5, y + 0.5);
      if (p.a * p.a + p.b * p.b > 1.0) continue;
      sample_latlong(map, direction_from_point(p), out.pixel(x, y));
    }
  }
  return out;
}

}  // namespace

Vec3 ball_direction(DiskPoint p) {
  p = clamp_to_disk(p);
  const double nz = std::sqrt(std::max(0.0, 1.0 - p.a * p.a - p.b * p.b));
  // r = 2 (n.v) n - v with v = +z, n.v = nz.
  return {2.0 * nz * p.a, 2.0 * nz * p.b, 2.0 * nz * nz - 1.0};
}

DiskPoint ball_point_from_direction(Vec3 d) {
  const Vec3 h = normalize(d) + Vec3{0.0, 0.0, 1.0};
  const double len = length(h);
  if (len < 1e-12) return {0.0, 1.0};
  return {h.x / len, h.y / len};
}

Vec3 angular_direction(DiskPoint p) {
  p = clamp_to_disk(p);
  const double rho = std::hypot(p.a, p.b);
  if (rho == 0.0) return {0.0, 0.0, 1.0};
  const double s = std::sin(kPi * rho) / rho;
  return {p.a * s, p.b * s, std::cos(kPi * rho)};
}

DiskPoint angular_point_from_direction(Vec3 d) {
  const double q = std::hypot(d.x, d.y);
  if (q == 0.0) return d.z >= 0.0 ? DiskPoint{0.0, 0.0} : DiskPoint{0.0, 1.0};
  // rho = acos(z / |d|) / pi, in the atan2 form that stays accurate near +-z.
  const double rho = std::atan2(q, d.z) / kPi;
  return {rho * d.x / q, rho * d.y / q};
}

Image latlong_from_ball(const Image& ball, const Circle& circle, int width) {
  return latlong_from_disk(ball, circle, width, ball_point_from_direction);
}

Image ball_from_latlong(const Image& map, int size) {
  return disk_from_latlong(map, size, ball_direction);
}

Image latlong_from_angular(const Image& angular, const Circle& circle, int width) {
  return latlong_from_disk(angular, circle, width, angular_point_from_direction);
}

Image angular_from_latlong(const Image& map, int size) {
  return disk_from_latlong(map, size, angular_direction);
}

}  // namespace relight::math
