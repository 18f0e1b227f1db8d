#include "math/ball_view.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <fmt/format.h>

#include "math/latlong.h"

namespace relight::math {

namespace {
constexpr double kPiHere = 3.14159265358979323846;
}  // namespace

double focal_px_from_fov(double fov_deg, int width) {
  return 0.5 * width / std::tan(0.5 * fov_deg * kPiHere / 180.0);
}

double focal_px_from_lens(double focal_mm, double sensor_width_mm, int width) {
  return focal_mm / sensor_width_mm * width;
}

double fov_from_35mm(double focal_35mm, int width, int height) {
  const double diag_35mm = std::hypot(36.0, 24.0);
  const double focal_px = focal_35mm / diag_35mm * std::hypot(width, height);
  return 2.0 * std::atan(0.5 * width / focal_px) * 180.0 / kPiHere;
}

const char* fov_source_name(FovSource s) {
  switch (s) {
    case FovSource::manifest: return "manifest";
    case FovSource::exif_35mm: return "EXIF 35mm-equivalent";
    case FovSource::exif_focal_sensor: return "EXIF focal + sensor";
    case FovSource::orthographic: break;
  }
  return "orthographic default";
}

std::string FieldOfView::describe() const {
  if (!fov_deg) return fov_source_name(source);
  return fmt::format("{:.2f} deg ({})", *fov_deg, fov_source_name(source));
}

FieldOfView resolve_field_of_view(std::optional<double> manifest_fov_deg, const ExifLens& exif,
                                  int width, int height) {
  const auto usable = [](double v) { return std::isfinite(v) && v > 0.01 && v < 179.99; };
  FieldOfView out;
  if (manifest_fov_deg && usable(*manifest_fov_deg)) {
    out.fov_deg = manifest_fov_deg;
    out.source = FovSource::manifest;
  } else if (exif.focal_35mm && width > 0 && height > 0 &&
             usable(fov_from_35mm(*exif.focal_35mm, width, height))) {
    out.fov_deg = fov_from_35mm(*exif.focal_35mm, width, height);
    out.source = FovSource::exif_35mm;
  } else if (exif.focal_mm && exif.sensor_width_mm &&
             usable(2.0 * std::atan(*exif.sensor_width_mm / (2.0 * *exif.focal_mm)) * 180.0 /
                    kPiHere)) {
    out.fov_deg = 2.0 * std::atan(*exif.sensor_width_mm / (2.0 * *exif.focal_mm)) * 180.0 / kPiHere;
    out.source = FovSource::exif_focal_sensor;
  }
  return out;
}

BallView BallView::orthographic(const Circle& circle) {
  BallView v;
  v.circle_ = circle;
  return v;
}

BallView BallView::perspective(const Circle& circle, int width, int height, double focal_px) {
  assert(focal_px > 0);
  BallView v;
  v.circle_ = circle;
  v.focal_ = focal_px;
  v.px_ = width / 2.0;
  v.py_ = height / 2.0;
  // The image of the ball's tangent cone (axis theta off the optical axis, half-angle alpha)
  // is an ellipse centred at rho_c = f (tan(theta + alpha) + tan(theta - alpha)) / 2 from the
  // principal point, semi-axes a (radial) and b; `circle` is taken as the circle fitted to it:
  // the same centre and r = its mean distance from the centre. Solved by nested bisection (both are monotonic).
  const double ux0 = circle.cx - v.px_, uy0 = circle.cy - v.py_;
  const double rho_c = std::hypot(ux0, uy0);
  const double f = focal_px;
  const auto theta_for = [&](double alpha) {
    double lo = 0, hi = 0.5 * kPiHere - alpha - 1e-9;
    for (int it = 0; it < 64; ++it) {
      const double m = 0.5 * (lo + hi);
      (0.5 * f * (std::tan(m + alpha) + std::tan(m - alpha)) < rho_c ? lo : hi) = m;
    }
    return 0.5 * (lo + hi);
  };
  const auto mean_axis = [&](double alpha, double theta) {
    const double a = 0.5 * f * (std::tan(theta + alpha) - std::tan(theta - alpha));
    const double k = (rho_c * std::sin(theta) + f * std::cos(theta)) / std::cos(alpha);
    const double b = std::sqrt(std::max(0.0, k * k - rho_c * rho_c - f * f));
    // Mean distance from the centre to the ellipse over the polar angle (what a geometric
    // circle fit to the outline gives).
    double sum = 0;
    for (int i = 0; i < 64; ++i) {
      const double t = 2 * kPiHere * (i + 0.5) / 64, c = std::cos(t), sn = std::sin(t);
      sum += a * b / std::sqrt(b * b * c * c + a * a * sn * sn);
    }
    return sum / 64;
  };
  double lo = 0, hi = 0.5 * kPiHere - 1e-6;
  double theta = 0;
  for (int it = 0; it < 64; ++it) {
    const double m = 0.5 * (lo + hi);
    const double t = theta_for(m);
    if (t + m >= 0.5 * kPiHere - 1e-6 || mean_axis(m, t) > circle.r) {
      hi = m;
    } else {
      lo = m;
      theta = t;
    }
  }
  v.alpha_ = std::max(0.5 * (lo + hi), 1e-9);
  theta = theta_for(v.alpha_);
  const double ux = rho_c > 0 ? ux0 / rho_c : 0, uy = rho_c > 0 ? -uy0 / rho_c : 0;
  v.axis_ = normalize(Vec3{std::sin(theta) * ux, std::sin(theta) * uy, -std::cos(theta)});
  v.distance_ = 1.0 / std::sin(v.alpha_);
  return v;
}

Vec3 BallView::ray(double x, double y) const {
  return normalize(Vec3{(x - px_) / focal_, -(y - py_) / focal_, -1.0});
}

bool BallView::sees_ball(double x, double y) const {
  if (!is_perspective()) {  // probe.h's disk test, expression for expression
    const DiskPoint p = disk_from_image_coord(circle_, x, y);
    return p.a * p.a + p.b * p.b <= 1.0;
  }
  return dot(ray(x, y), axis_) >= std::cos(alpha_);
}

Vec3 BallView::direction_at(double x, double y) const {
  if (!is_perspective()) return ball_direction(disk_from_image_coord(circle_, x, y));
  const Vec3 q = ray(x, y);
  const Vec3 c = distance_ * axis_;
  const double qc = dot(q, c);
  const double disc = std::max(0.0, qc * qc - dot(c, c) + 1.0);
  const Vec3 n = normalize((qc - std::sqrt(disc)) * q - c);
  return normalize(q - 2.0 * dot(q, n) * n);
}

void BallView::image_of(Vec3 d, double& x, double& y) const {
  if (!is_perspective()) {
    image_coord_from_disk(circle_, ball_point_from_direction(d), x, y);
    return;
  }
  d = normalize(d);
  const Vec3 c = distance_ * axis_;
  // Fixed point n = normalize(d - q(n)): the normal bisects the reflected direction and the
  // reversed ray; q changes by ~1/distance per unit change of n, so this contracts quickly.
  Vec3 n = normalize(d - axis_);
  if (!(length(d - axis_) > 1e-12)) n = normalize(cross(axis_, Vec3{0, 1, 0}));
  for (int it = 0; it < 50; ++it) {
    const Vec3 q = normalize(c + n);
    const Vec3 h = d - q;
    if (!(length(h) > 1e-12)) break;
    const Vec3 next = normalize(h);
    const double change = length(next - n);
    n = next;
    if (change < 1e-13) break;
  }
  const Vec3 p = c + n;
  x = px_ + focal_ * p.x / -p.z;
  y = py_ - focal_ * p.y / -p.z;
}

namespace {

// Bilinear lookup at (x, y) over the taps whose pixel centres see the ball (weights
// renormalised), else the nearest pixel pulled toward the ball's centre: probe.cpp's
// sample_in_disk with the view's own outline.
void sample_on_ball(const Image& image, const BallView& view, double x, double y, float* out) {
  const double fx = x - 0.5, fy = y - 0.5;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double tx = fx - x0, ty = fy - y0;
  const int ch = image.channels;
  double acc[4] = {0, 0, 0, 0};
  double total = 0;
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const int px = x0 + a, py = y0 + b;
      const double w = (a ? tx : 1 - tx) * (b ? ty : 1 - ty);
      if (w <= 0 || px < 0 || py < 0 || px >= image.width || py >= image.height ||
          !view.sees_ball(px + 0.5, py + 0.5))
        continue;
      const float* p = image.pixel(px, py);
      for (int c = 0; c < ch; ++c) acc[c] += w * p[c];
      total += w;
    }
  if (total > 0) {
    for (int c = 0; c < ch; ++c) out[c] = static_cast<float>(acc[c] / total);
    return;
  }
  const Circle& k = view.circle();
  double dx = x - k.cx, dy = y - k.cy;
  const double dist = std::hypot(dx, dy), keep = std::max(k.r - 1.0, 0.0);
  if (dist > keep && dist > 0) dx *= keep / dist, dy *= keep / dist;
  const int px = std::clamp(static_cast<int>(std::floor(k.cx + dx)), 0, image.width - 1);
  const int py = std::clamp(static_cast<int>(std::floor(k.cy + dy)), 0, image.height - 1);
  const float* p = image.pixel(px, py);
  for (int c = 0; c < ch; ++c) out[c] = p[c];
}

}  // namespace

Image latlong_from_ball_view(const Image& ball, const BallView& view, int width) {
  if (!view.is_perspective()) return latlong_from_ball(ball, view.circle(), width);
  assert(width >= 2 && !ball.empty() && ball.channels <= 4);
  const int height = width / 2;
  Image out(width, height, ball.channels);
  out.attributes = ball.attributes;
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      double x = 0, y = 0;
      view.image_of(latlong_pixel_direction(i, j, width, height), x, y);
      sample_on_ball(ball, view, x, y, out.pixel(i, j));
    }
  return out;
}

}  // namespace relight::math
