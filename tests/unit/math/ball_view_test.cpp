// The perspective mirror-ball model against an independent ray tracer: a sphere placed at a
// known 3D position in front of a pinhole camera is traced here per pixel (own intersection
// code, not BallView's), and BallView, built only from the sphere's image circle, must give
// the same reflected directions; the orthographic view must be probe.h's mapping bit for bit.
#include "math/ball_view.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "math/probe.h"

using namespace relight;
using namespace relight::math;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Setup {
  int w = 640, h = 480;
  double fov_deg = 60;
  Vec3 centre;   // ball centre, camera frame
  double radius = 1;
  double f() const { return 0.5 * w / std::tan(0.5 * fov_deg * kDeg); }
};

// Outline of the traced sphere: the image points where rays graze it, found by bisection on
// each image ray from the centre's projection outward; then a least-squares (Kasa) circle.
Circle outline_circle(const Setup& s) {
  const double f = s.f();
  const double pcx = s.w / 2.0 + f * s.centre.x / -s.centre.z;
  const double pcy = s.h / 2.0 - f * s.centre.y / -s.centre.z;
  auto hits = [&](double x, double y) {
    const Vec3 q = normalize(Vec3{(x - s.w / 2.0) / f, -(y - s.h / 2.0) / f, -1});
    const double b = dot(q, s.centre);
    return b * b - dot(s.centre, s.centre) + s.radius * s.radius >= 0;
  };
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sxz = 0, syz = 0, sz = 0;
  const int n = 360;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * 3.14159265358979323846 * k / n;
    double lo = 0, hi = s.w;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (lo + hi);
      (hits(pcx + m * std::cos(t), pcy + m * std::sin(t)) ? lo : hi) = m;
    }
    const double x = pcx + lo * std::cos(t), y = pcy + lo * std::sin(t), z = x * x + y * y;
    sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y, sxz += x * z, syz += y * z, sz += z;
  }
  // Solve [sxx sxy sx; sxy syy sy; sx sy n] [a b c] = [sxz syz sz]; centre (a/2, b/2).
  const double M[3][3] = {{sxx, sxy, sx}, {sxy, syy, sy}, {sx, sy, double(n)}};
  const double v[3] = {sxz, syz, sz};
  auto det = [](const double A[3][3]) {
    return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
           A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  };
  double sol[3];
  for (int c = 0; c < 3; ++c) {
    double A[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A[i][j] = j == c ? v[i] : M[i][j];
    sol[c] = det(A) / det(M);
  }
  // Centre from the algebraic fit (the ellipse's centre); radius: the mean distance to the
  // outline over the polar angle about it (a geometric circle fit, as the detector does).
  const double cx = sol[0] / 2, cy = sol[1] / 2;
  double r = 0;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * 3.14159265358979323846 * (k + 0.5) / n;
    double lo = 0, hi = s.w;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (lo + hi);
      (hits(cx + m * std::cos(t), cy + m * std::sin(t)) ? lo : hi) = m;
    }
    r += lo / n;
  }
  return {cx, cy, r};
}

// Traced reflection at pixel position (x, y), or false when the ray misses.
bool traced(const Setup& s, double x, double y, Vec3& d) {
  const double f = s.f();
  const Vec3 q = normalize(Vec3{(x - s.w / 2.0) / f, -(y - s.h / 2.0) / f, -1});
  const double b = dot(q, s.centre);
  const double disc = b * b - dot(s.centre, s.centre) + s.radius * s.radius;
  if (disc < 0) return false;
  const Vec3 p = (b - std::sqrt(disc)) * q;
  const Vec3 n = (1.0 / s.radius) * (p - s.centre);
  d = q - 2 * dot(q, n) * n;
  return true;
}

double angle_deg(Vec3 a, Vec3 b) {
  return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.0, 1.0)) / kDeg;
}

}  // namespace

TEST_CASE("ball_view: perspective directions match a traced sphere at centre, edge, corner") {
  for (const double fov : {20.0, 60.0, 90.0})
    for (const int where : {0, 1, 2}) {
      Setup s;
      s.fov_deg = fov;
      // Ball direction: image centre, right edge (80 % of the half width), top-left corner.
      const double u = where == 0 ? 0 : 0.8 * (where == 1 ? 1 : -1), v = where == 2 ? 0.75 : 0;
      const double tx = std::tan(0.5 * fov * kDeg);
      const double dist = 10;
      s.centre = dist * normalize(Vec3{u * tx, v * tx * s.h / s.w, -1});
      s.radius = dist * std::sin(0.06 * fov * kDeg);
      const Circle c = outline_circle(s);
      const BallView view = BallView::perspective(c, s.w, s.h, s.f());
      double worst = 0, worst_inv = 0, orth_worst = 0;
      const BallView orth = BallView::orthographic(c);
      for (int k = 0; k < 400; ++k) {
        // Sample disk points up to 0.9 of the radius (the rim is where any circle-based
        // model is coarsest: tens of degrees per pixel).
        const double rho = 0.9 * std::sqrt((k % 20 + 0.5) / 20.0), t = 0.314159 * (k / 20);
        const double x = c.cx + rho * c.r * std::cos(t), y = c.cy + rho * c.r * std::sin(t);
        Vec3 truth;
        if (!traced(s, x, y, truth)) continue;
        worst = std::max(worst, angle_deg(view.direction_at(x, y), truth));
        orth_worst = std::max(orth_worst, angle_deg(orth.direction_at(x, y), truth));
        double ix = 0, iy = 0;
        view.image_of(truth, ix, iy);
        worst_inv = std::max(worst_inv, std::hypot(ix - x, iy - y) / c.r);
      }
      INFO("fov " << fov << " where " << where << ": worst " << worst << " deg, orthographic "
                  << orth_worst << " deg, inverse " << worst_inv << " r");
      MESSAGE("fov " << fov << " where " << where << ": perspective worst " << worst
                     << " deg, orthographic worst " << orth_worst << " deg");
      CHECK(worst <= (fov >= 90 && where == 2 ? 3.0 : 1.0));  // 44 deg off-axis: an ellipse of 1.4:1
      CHECK(worst_inv <= 0.01);
      if (where != 0 && fov >= 60) CHECK(orth_worst > 5.0);  // the error this model removes
    }
}

TEST_CASE("ball_view: orthographic view is probe.h's mapping exactly") {
  const Circle c{40.5, 30.25, 20};
  const BallView v = BallView::orthographic(c);
  for (double x = 22; x < 60; x += 3.7)
    for (double y = 12; y < 50; y += 4.1) {
      const Vec3 a = v.direction_at(x, y);
      const Vec3 b = ball_direction(disk_from_image_coord(c, x, y));
      CHECK(a.x == b.x);
      CHECK(a.y == b.y);
      CHECK(a.z == b.z);
    }
  Image ball(80, 60, 3);
  for (std::size_t i = 0; i < ball.data.size(); ++i) ball.data[i] = static_cast<float>(i % 97) / 7.0f;
  const Image a = latlong_from_ball_view(ball, v, 64), b = latlong_from_ball(ball, c, 64);
  CHECK(a.data == b.data);
}

TEST_CASE("ball_view: focal length from the field of view or the lens") {
  CHECK(focal_px_from_fov(90, 1000) == doctest::Approx(500));
  CHECK(focal_px_from_lens(35, 36, 3600) == doctest::Approx(3500));
  // A long lens tends to the orthographic model: 1 degree field, ball at the centre.
  Setup s;
  s.fov_deg = 1;
  s.centre = {0, 0, -1000};
  s.radius = 1000 * std::sin(0.05 * kDeg);
  const Circle c = outline_circle(s);
  const BallView p = BallView::perspective(c, s.w, s.h, s.f()), o = BallView::orthographic(c);
  for (double a = -0.8; a <= 0.8; a += 0.2)
    CHECK(angle_deg(p.direction_at(c.cx + a * c.r, c.cy + 0.3 * c.r), o.direction_at(c.cx + a * c.r, c.cy + 0.3 * c.r)) < 0.1);
}

TEST_CASE("field of view: 35 mm equivalent on the diagonal, the manifest first, then EXIF") {
  // 3:2 landscape: the 36 mm width directly; 3:2 portrait: the 24 mm width; 4:3: the diagonal.
  CHECK(fov_from_35mm(50, 3000, 2000) == doctest::Approx(2 * std::atan(18.0 / 50) / kDeg));
  CHECK(fov_from_35mm(50, 2000, 3000) == doctest::Approx(2 * std::atan(12.0 / 50) / kDeg));
  const double diag = std::hypot(36.0, 24.0);  // 43.27 mm; a 4:3 picture's width is 0.8 diag
  CHECK(fov_from_35mm(26, 4000, 3000) == doctest::Approx(2 * std::atan(0.4 * diag / 26) / kDeg));
  ExifLens lens;
  FieldOfView f = resolve_field_of_view(std::nullopt, lens, 3000, 2000);
  CHECK_FALSE(f.fov_deg);
  CHECK(f.source == FovSource::orthographic);
  CHECK(f.guessed());
  CHECK(f.describe() == "orthographic default");
  lens.focal_mm = 35;
  f = resolve_field_of_view(std::nullopt, lens, 3000, 2000);
  CHECK_FALSE(f.fov_deg);  // a focal length without a sensor size says nothing
  lens.sensor_width_mm = 23.5;
  f = resolve_field_of_view(std::nullopt, lens, 3000, 2000);
  CHECK(f.source == FovSource::exif_focal_sensor);
  CHECK(*f.fov_deg == doctest::Approx(2 * std::atan(23.5 / 70) / kDeg));
  lens.focal_35mm = 52;
  f = resolve_field_of_view(std::nullopt, lens, 3000, 2000);
  CHECK(f.source == FovSource::exif_35mm);
  CHECK(*f.fov_deg == doctest::Approx(2 * std::atan(18.0 / 52) / kDeg));
  CHECK(f.describe() == "38.19 deg (EXIF 35mm-equivalent)");
  f = resolve_field_of_view(40.0, lens, 3000, 2000);
  CHECK(f.source == FovSource::manifest);
  CHECK(*f.fov_deg == 40.0);
  CHECK_FALSE(f.guessed());
  lens = {};
  lens.focal_35mm = 0.001;  // nonsense: a 179.99+ degree lens is ignored
  CHECK_FALSE(resolve_field_of_view(std::nullopt, lens, 3000, 2000).fov_deg);
}
