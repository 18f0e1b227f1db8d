#include "math/ball_detect.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "math/resize.h"

namespace relight::math {

namespace {

constexpr double kTwoPi = 6.283185307179586;

/// A one-channel float plane (the working image).
struct Plane {
  int w = 0;
  int h = 0;
  std::vector<float> v;
  float at(int x, int y) const { return v[static_cast<std::size_t>(y) * w + x]; }
  float& at(int x, int y) { return v[static_cast<std::size_t>(y) * w + x]; }
  /// Bilinear sample at continuous coordinates (pixel centres at +0.5), edges clamped.
  double sample(double x, double y) const {
    const double fx = std::clamp(x - 0.5, 0.0, w - 1.0);
    const double fy = std::clamp(y - 0.5, 0.0, h - 1.0);
    const int x0 = std::min(static_cast<int>(fx), w - 1);
    const int y0 = std::min(static_cast<int>(fy), h - 1);
    const int x1 = std::min(x0 + 1, w - 1);
    const int y1 = std::min(y0 + 1, h - 1);
    const double tx = fx - x0;
    const double ty = fy - y0;
    return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x1, y0)) +
           ty * ((1 - tx) * at(x0, y1) + tx * at(x1, y1));
  }
};

double percentile(std::vector<float> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// Luminance, log-compressed relative to the image's 99th percentile: tone = log1p(16 l / p99)
// / log1p(16), so 8-bit codes and linear HDR give similar edge contrasts.
Plane tone_plane(const Image& img) {
  Plane p{img.width, img.height, std::vector<float>(img.pixel_count(), 0.0f)};
  for (std::size_t i = 0; i < img.pixel_count(); ++i) {
    const float* px = img.data.data() + i * img.channels;
    double l = img.channels >= 3 ? 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2] : px[0];
    if (!std::isfinite(l) || l < 0) l = 0;
    p.v[i] = static_cast<float>(l);
  }
  std::vector<float> sample;
  const std::size_t step = std::max<std::size_t>(1, p.v.size() / 20000);
  for (std::size_t i = 0; i < p.v.size(); i += step) sample.push_back(p.v[i]);
  double scale = percentile(sample, 0.99);
  if (!(scale > 0)) scale = *std::max_element(p.v.begin(), p.v.end());
  if (!(scale > 0)) scale = 1;
  const double norm = 1.0 / std::log1p(16.0);
  for (float& x : p.v) x = static_cast<float>(std::log1p(16.0 * x / scale) * norm);
  return p;
}

// Separable Gaussian blur with standard deviation sigma (pixels), edges clamped.
Plane blur(const Plane& in, double sigma) {
  const int rad = std::max(1, static_cast<int>(std::ceil(2.5 * sigma)));
  std::vector<double> k(2 * rad + 1);
  double sum = 0;
  for (int i = -rad; i <= rad; ++i) sum += k[i + rad] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& x : k) x /= sum;
  Plane tmp = in, out = in;
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      double acc = 0;
      for (int i = -rad; i <= rad; ++i) acc += k[i + rad] * in.at(std::clamp(x + i, 0, in.w - 1), y);
      tmp.at(x, y) = static_cast<float>(acc);
    }
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      double acc = 0;
      for (int i = -rad; i <= rad; ++i) acc += k[i + rad] * tmp.at(x, std::clamp(y + i, 0, in.h - 1));
      out.at(x, y) = static_cast<float>(acc);
    }
  return out;
}

Plane downscale(const Plane& in, int factor) {
  if (factor <= 1) return in;
  Image im(in.w, in.h, 1);
  im.data = in.v;
  const Image small = resize_area(im, std::max(1, in.w / factor), std::max(1, in.h / factor));
  return {small.width, small.height, small.data};
}

struct EdgePoint {
  int x, y;
  float gx, gy, mag;
};

// Sobel edges kept after non-maximum suppression along the gradient, above a threshold set
// from the image's own gradient distribution.
std::vector<EdgePoint> edge_points(const Plane& p) {
  Plane gx{p.w, p.h, std::vector<float>(p.v.size(), 0)}, gy = gx, mag = gx;
  for (int y = 1; y + 1 < p.h; ++y)
    for (int x = 1; x + 1 < p.w; ++x) {
      const float a = p.at(x - 1, y - 1), b = p.at(x, y - 1), c = p.at(x + 1, y - 1);
      const float d = p.at(x - 1, y), f = p.at(x + 1, y);
      const float g = p.at(x - 1, y + 1), h = p.at(x, y + 1), i = p.at(x + 1, y + 1);
      gx.at(x, y) = (c + 2 * f + i) - (a + 2 * d + g);
      gy.at(x, y) = (g + 2 * h + i) - (a + 2 * b + c);
      mag.at(x, y) = std::hypot(gx.at(x, y), gy.at(x, y));
    }
  const double thr = std::max(0.04, 0.25 * percentile(mag.v, 0.995));
  std::vector<EdgePoint> out;
  for (int y = 1; y + 1 < p.h; ++y)
    for (int x = 1; x + 1 < p.w; ++x) {
      const float m = mag.at(x, y);
      if (m < thr) continue;
      const int dx = static_cast<int>(std::lround(gx.at(x, y) / m));
      const int dy = static_cast<int>(std::lround(gy.at(x, y) / m));
      if (m < mag.at(x + dx, y + dy) || m < mag.at(x - dx, y - dy)) continue;
      out.push_back({x, y, gx.at(x, y), gy.at(x, y), m});
    }
  return out;
}

struct Coarse {
  double cx, cy, r, support;
};

// Gradient Hough: centre peaks, then the best radius of each (coarse pixel units).
std::vector<Coarse> hough_candidates(const Plane& p, const std::vector<EdgePoint>& edges,
                                     int rmin, int rmax, int peaks_wanted) {
  std::vector<Coarse> out;
  if (rmax < rmin || edges.empty()) return out;
  Plane acc{p.w, p.h, std::vector<float>(p.v.size(), 0)};
  for (const EdgePoint& e : edges) {
    const double ux = e.gx / e.mag, uy = e.gy / e.mag;
    for (int s = -1; s <= 1; s += 2)
      for (int r = rmin; r <= rmax; ++r) {
        const int cx = static_cast<int>(std::lround(e.x + 0.5 + s * r * ux - 0.5));
        const int cy = static_cast<int>(std::lround(e.y + 0.5 + s * r * uy - 0.5));
        if (cx < 0 || cy < 0 || cx >= p.w || cy >= p.h) break;
        acc.at(cx, cy) += 1.0f / static_cast<float>(r);  // a full rim gives ~2 pi per radius
      }
  }
  const Plane smooth = blur(acc, 1.0);
  struct Peak {
    int x, y;
    float v;
  };
  std::vector<Peak> peaks;
  for (int y = 0; y < p.h; ++y)
    for (int x = 0; x < p.w; ++x) {
      const float v = smooth.at(x, y);
      if (v <= 0) continue;
      bool is_max = true;
      for (int dy = -2; dy <= 2 && is_max; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if ((dx || dy) && xx >= 0 && yy >= 0 && xx < p.w && yy < p.h &&
              (smooth.at(xx, yy) > v || (smooth.at(xx, yy) == v && (dy < 0 || (dy == 0 && dx < 0))))) {
            is_max = false;
            break;
          }
        }
      if (is_max) peaks.push_back({x, y, v});
    }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.v > b.v; });
  if (static_cast<int>(peaks.size()) > peaks_wanted) peaks.resize(peaks_wanted);
  std::vector<double> hist(rmax + 2);
  for (const Peak& pk : peaks) {
    const double cx = pk.x + 0.5, cy = pk.y + 0.5;
    std::fill(hist.begin(), hist.end(), 0.0);
    for (const EdgePoint& e : edges) {
      const double dx = e.x + 0.5 - cx, dy = e.y + 0.5 - cy;
      const double d = std::hypot(dx, dy);
      if (d < rmin - 1 || d > rmax + 1 || d == 0) continue;
      if (std::abs(dx * e.gx + dy * e.gy) < 0.9 * d * e.mag) continue;
      hist[std::min<std::size_t>(hist.size() - 1, static_cast<std::size_t>(std::lround(d)))] += 1;
    }
    // Up to four radii per centre: a mirror ball may show concentric rings of its own.
    for (int pick = 0; pick < 4; ++pick) {
      double best = 0;
      int best_r = -1;
      for (int r = rmin; r <= rmax; ++r) {
        const double s = (hist[r - 1] + hist[r] + hist[r + 1]) / (kTwoPi * r);
        if (s > best) best = s, best_r = r;
      }
      if (best_r < 0 || best < 0.15) break;
      out.push_back({cx, cy, static_cast<double>(best_r), best});
      const int clear = std::max(2, best_r / 8);
      for (int r = std::max(0, best_r - clear); r <= std::min(rmax + 1, best_r + clear); ++r) hist[r] = 0;
    }
  }
  return out;
}

struct RimRay {
  double x, y, strength;  // the rim's radial step, image coords
};

// How much of the interior's radial change is one concentric step of one sign (a ring, a
// lens, a plate's lip): each ray's steps over s in [0.25 r, 0.6 r] (the outer band shows what
// is behind the ball, often one backdrop: a legitimate ring) are scaled by that ray's largest
// |step|: each of its edges (local maxima of |step|, >= half the largest) counts +-1 by its sign,
// summed over rays per radius, and the largest |sum| over 1.5 px is divided by the number of
// rays with an edge (a small bright spot crossed by a few rays weighs a few rays). A
// mirror ball's reflection crosses the rays at scattered radii and with either sign, so this is
// small; a washer gives ~1.
double concentric_step(const Plane& t, double cx, double cy, double r) {
  const int rays = std::clamp(static_cast<int>(kTwoPi * r / 1.5), 48, 720);
  const double h = 0.5, s0 = 0.25 * r;
  const int n = std::max(1, static_cast<int>(0.35 * r / h));
  std::vector<double> sum(n, 0.0), steps(n);
  int counted = 0;
  for (int k = 0; k < rays; ++k) {
    const double ang = kTwoPi * (k + 0.5) / rays, ux = std::cos(ang), uy = std::sin(ang);
    double last = t.sample(cx + s0 * ux, cy + s0 * uy), biggest = 0;
    for (int i = 0; i < n; ++i) {
      const double s = s0 + (i + 1) * h;
      const double v = t.sample(cx + s * ux, cy + s * uy);
      steps[i] = v - last;
      biggest = std::max(biggest, std::abs(v - last));
      last = v;
    }
    // Edges only: local maxima of |step| of at least half the ray's largest and 0.015 (a slow
    // trend of the reflection, e.g. a sky brightening upward, is no ring).
    bool any = false;
    for (int i = 0; i < n; ++i) {
      const double a = std::abs(steps[i]);
      if (a < 0.015 || a < 0.5 * biggest) continue;
      if ((i > 0 && std::abs(steps[i - 1]) > a) || (i + 1 < n && std::abs(steps[i + 1]) > a)) continue;
      sum[i] += steps[i] > 0 ? 1.0 : -1.0;
      any = true;
    }
    counted += any ? 1 : 0;
  }
  double best = 0;
  for (int i = 0; i < n; ++i) {
    double acc = 0;
    for (int j = std::max(0, i - 1); j <= std::min(n - 1, i + 1); ++j) acc += sum[j];
    best = std::max(best, std::abs(acc));
  }
  return counted > 0 ? std::min(1.0, best / counted) : 0.0;
}

// Strongest radial step of each ray within [r - band, r + band], sub-pixel (parabola).
std::vector<RimRay> sample_rays(const Plane& t, double cx, double cy, double r, double band) {
  const int rays = std::clamp(static_cast<int>(kTwoPi * r / 1.5), 48, 720);
  const double h = 0.5;
  std::vector<RimRay> out;
  out.reserve(rays);
  std::vector<double> prof;
  for (int k = 0; k < rays; ++k) {
    const double ang = kTwoPi * (k + 0.5) / rays;
    const double ux = std::cos(ang), uy = std::sin(ang);
    const double s0 = std::max(0.3 * r, r - band), s1 = r + band;
    const int n = static_cast<int>((s1 - s0) / h) + 1;
    prof.assign(n + 2, 0);
    for (int i = 0; i < n + 2; ++i) {
      const double s = s0 + (i - 1) * h;
      prof[i] = t.sample(cx + s * ux, cy + s * uy);
    }
    double best = -1, bpos = r;
    std::vector<double> d(n);
    for (int i = 0; i < n; ++i) d[i] = std::abs(prof[i + 2] - prof[i]);
    int bi = 0;
    for (int i = 0; i < n; ++i)
      if (d[i] > best) best = d[i], bi = i;
    // The ball's rim is its OUTERMOST step: a dark rim line (the ball reflecting what is
    // behind it, darkened by the chrome) gives a second, inner step; take the outermost local
    // maximum of at least half the strongest.
    for (int i = n - 2; i > bi; --i)
      if (d[i] >= 0.5 * best && d[i] >= d[i - 1] && d[i] >= d[i + 1]) {
        bi = i;
        best = d[i];
        break;
      }
    double off = 0;
    if (bi > 0 && bi + 1 < n) {
      const double den = d[bi - 1] - 2 * d[bi] + d[bi + 1];
      if (den < 0) off = std::clamp(0.5 * (d[bi - 1] - d[bi + 1]) / den, -0.5, 0.5);
    }
    bpos = s0 + (bi + off) * h;
    out.push_back({cx + bpos * ux, cy + bpos * uy, best});
  }
  return out;
}

// Robust geometric circle fit (Gauss-Newton, Tukey weights x step strength). Returns the
// residual scale used for the final weights.
double fit_circle(const std::vector<RimRay>& rays, double& cx, double& cy, double& r) {
  double sigma = std::max(1.0, 0.05 * r);
  for (int it = 0; it < 12; ++it) {
    double A[3][3] = {}, b[3] = {};
    std::vector<double> res;
    for (const RimRay& ray : rays) {
      const double dx = ray.x - cx, dy = ray.y - cy, d = std::hypot(dx, dy);
      if (d <= 0) continue;
      const double e = d - r;
      res.push_back(std::abs(e));
      const double u = e / (4.685 * sigma);
      if (std::abs(u) >= 1) continue;
      const double w = ray.strength * (1 - u * u) * (1 - u * u);
      const double J[3] = {-dx / d, -dy / d, -1.0};
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) A[i][j] += w * J[i] * J[j];
        b[i] -= w * J[i] * e;
      }
    }
    // Solve the 3x3 system by Cramer's rule.
    const auto det3 = [](const double M[3][3]) {
      return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
             M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
             M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    };
    const double det = det3(A);
    if (!(std::abs(det) > 1e-18)) break;
    double delta[3];
    for (int c = 0; c < 3; ++c) {
      double M[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M[i][j] = j == c ? b[i] : A[i][j];
      delta[c] = det3(M) / det;
    }
    cx += delta[0], cy += delta[1], r += delta[2];
    if (!(r > 1)) return sigma;
    std::nth_element(res.begin(), res.begin() + static_cast<std::ptrdiff_t>(res.size() / 2), res.end());
    sigma = std::clamp(1.4826 * res[res.size() / 2], 0.25, std::max(1.0, 0.05 * r));
    if (std::abs(delta[0]) + std::abs(delta[1]) + std::abs(delta[2]) < 1e-4) break;
  }
  return sigma;
}

// Local contrast: mean |Laplacian| of `t` (high for detail, ~0 for smooth shading such as a
// matte ball's) over pixels whose centres satisfy `keep`, on a sparse grid.
template <typename Keep>
double mean_detail(const Plane& t, int x0, int y0, int x1, int y1, Keep keep) {
  x0 = std::max(x0, 1), y0 = std::max(y0, 1), x1 = std::min(x1, t.w - 2), y1 = std::min(y1, t.h - 2);
  const int step = std::max(1, static_cast<int>(std::sqrt((double)(x1 - x0 + 1) * (y1 - y0 + 1) / 20000.0)));
  double sum = 0, n = 0;
  for (int y = y0; y <= y1; y += step)
    for (int x = x0; x <= x1; x += step) {
      if (!keep(x + 0.5, y + 0.5)) continue;
      sum += std::abs(t.at(x + 1, y) + t.at(x - 1, y) + t.at(x, y + 1) + t.at(x, y - 1) - 4 * t.at(x, y));
      n += 1;
    }
  return n > 0 ? sum / n : 0.0;
}

BallCircle refine_and_score(const Plane& t, double image_grad, double bright, Coarse c) {
  double cx = c.cx, cy = c.cy, r = c.r;
  std::vector<RimRay> rays;
  double band = std::max(3.0, 0.15 * r);
  for (int pass = 0; pass < 3; ++pass) {
    rays = sample_rays(t, cx, cy, r, band);
    fit_circle(rays, cx, cy, r);
    if (!(r > 1.5) || !std::isfinite(cx + cy + r)) return {};
    band = std::max(2.0, 0.05 * r);
  }
  // Score on a wider band, so a ray whose step is NOT on the rim lands anywhere in it: chance
  // agreement is tol / band, and `rim` below is corrected for it.
  band = std::max(4.0, 0.12 * r);
  rays = sample_rays(t, cx, cy, r, band);
  const double tol = std::max(0.6, 0.02 * r);
  std::vector<float> strengths;
  for (const RimRay& ray : rays) strengths.push_back(static_cast<float>(ray.strength));
  const double floor_strength = std::max(0.03, 0.25 * percentile(strengths, 0.75));
  // Rays without a step (the ball reflecting what is behind it matches the background there)
  // are no evidence either way; of the others, the share on the circle (less chance) is the
  // rim's consistency, and the share of rays with a step scales it by half at most.
  int on_rim = 0, strong = 0;
  for (const RimRay& ray : rays) {
    if (ray.strength < floor_strength) continue;
    ++strong;
    if (std::abs(std::hypot(ray.x - cx, ray.y - cy) - r) <= tol) ++on_rim;
  }
  const double chance = tol / band;
  const double consistency =
      strong > 0 ? std::max(0.0, (static_cast<double>(on_rim) / strong - chance) / (1 - chance)) : 0.0;
  const double rim = consistency * (0.5 + 0.5 * strong / static_cast<double>(rays.size()));
  const double continuity = 1.0 - concentric_step(t, cx, cy, r);
  const double r_in = 0.85 * r;
  const auto inside = [&](double x, double y) { return (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r_in * r_in; };
  const int bx0 = static_cast<int>(cx - r_in), by0 = static_cast<int>(cy - r_in);
  const int bx1 = static_cast<int>(cx + r_in), by1 = static_cast<int>(cy + r_in);
  // Against the image at large and the ring just outside (a circle drawn inside the ball
  // itself has the ball's contrast on both sides).
  const double r_out0 = 1.1 * r, r_out1 = 1.5 * r;
  const auto around = [&](double x, double y) {
    const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
    return d2 >= r_out0 * r_out0 && d2 <= r_out1 * r_out1;
  };
  const double ring_grad = mean_detail(t, static_cast<int>(cx - r_out1), static_cast<int>(cy - r_out1),
                                         static_cast<int>(cx + r_out1), static_cast<int>(cy + r_out1), around);
  const double ref = 0.5 * (image_grad + ring_grad);
  const double q = ref > 0 ? mean_detail(t, bx0, by0, bx1, by1, inside) / ref : 0.0;
  const double contrast = q / (q + 1.5);
  double peak = 0;
  for (int y = std::max(0, by0); y <= std::min(t.h - 1, by1); ++y)
    for (int x = std::max(0, bx0); x <= std::min(t.w - 1, bx1); ++x)
      if (inside(x + 0.5, y + 0.5)) peak = std::max(peak, static_cast<double>(t.at(x, y)));
  const double highlight = 0.6 + 0.4 * std::pow(std::clamp(bright > 0 ? peak / bright : 0.0, 0.0, 1.0), 4);
  // Evidence grows with the rim's length: a tiny circle fits a few clutter edges by chance.
  const double arc = consistency * strong * kTwoPi * r / rays.size();
  const double size = arc / (arc + 10.0);
  const double conf = rim * size * (0.35 + 0.65 * contrast) * (0.5 + 0.5 * continuity) * highlight;
  return {cx, cy, r, std::clamp(conf, 0.0, 1.0)};
}

}  // namespace

BallSearch find_mirror_ball(const Image& rgb, const BallSearchOptions& options) {
  BallSearch out;
  if (rgb.width < 5 || rgb.height < 5 || rgb.channels < 1) return out;
  const Plane tone = tone_plane(rgb);
  const int longest = std::max(rgb.width, rgb.height);
  const int factor = std::max(1, (longest + options.work_size - 1) / std::max(16, options.work_size));
  const Plane coarse = blur(downscale(tone, factor), 1.0);
  const double shortest = std::min(rgb.width, rgb.height);
  const int rmin = std::max(2, static_cast<int>(std::floor(options.min_radius_fraction * shortest / factor)));
  const int rmax = static_cast<int>(std::ceil(options.max_radius_fraction * shortest / factor));
  const std::vector<EdgePoint> edges = edge_points(coarse);
  std::vector<Coarse> coarse_found = hough_candidates(coarse, edges, rmin, rmax, 16);
  const Plane fine = factor > 1 ? blur(tone, 0.5 * factor) : blur(tone, 0.7);
  const double image_grad = mean_detail(fine, 1, 1, fine.w - 2, fine.h - 2, [](double, double) { return true; });
  double bright = percentile(fine.v, 0.999);
  for (Coarse& c : coarse_found) {
    c.cx *= factor, c.cy *= factor, c.r *= factor;
    const BallCircle b = refine_and_score(fine, image_grad, bright, c);
    if (!(b.r > 0) || !(b.confidence > 0)) continue;
    if (b.r < 0.5 * options.min_radius_fraction * shortest || b.r > 1.1 * options.max_radius_fraction * shortest) continue;
    out.candidates.push_back(b);
  }
  std::sort(out.candidates.begin(), out.candidates.end(),
            [](const BallCircle& a, const BallCircle& b) { return a.confidence > b.confidence; });
  // Keep the best of near-duplicates (same circle reached from two coarse peaks).
  std::vector<BallCircle> kept;
  for (const BallCircle& c : out.candidates) {
    bool dup = false;
    for (const BallCircle& k : kept)
      if (std::hypot(c.cx - k.cx, c.cy - k.cy) < 0.2 * k.r && std::abs(c.r - k.r) < 0.2 * k.r) dup = true;
    if (!dup) kept.push_back(c);
    if (static_cast<int>(kept.size()) >= options.max_candidates) break;
  }
  out.candidates = std::move(kept);
  return out;
}

}  // namespace relight::math
