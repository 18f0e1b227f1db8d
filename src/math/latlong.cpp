#include "math/latlong.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>

namespace relight::math {

namespace {

// Column index wrapped into [0, width).
int wrap_column(long long i, int width) {
  long long m = i % width;
  if (m < 0) m += width;
  return static_cast<int>(m);
}

// One row (or one column) of linear weights: value at position x (in units of pixel centres,
// x = 0 is the first centre) is (1 - f) s[i0] + f s[i1].
struct LinearTap {
  int i0 = 0;
  int i1 = 0;
  double f = 0.0;
};

LinearTap circular_tap(double x, int n) {
  const double fl = std::floor(x);
  LinearTap t;
  t.f = x - fl;
  const auto base = static_cast<long long>(fl);
  t.i0 = wrap_column(base, n);
  t.i1 = wrap_column(base + 1, n);
  return t;
}

LinearTap clamped_tap(double y, int n) {
  y = std::clamp(y, 0.0, static_cast<double>(n - 1));
  LinearTap t;
  t.i0 = std::min(static_cast<int>(std::floor(y)), n - 1);
  t.i1 = std::min(t.i0 + 1, n - 1);
  t.f = y - t.i0;
  return t;
}

}  // namespace

Vec3 direction_from_latlong_coord(LatLongCoord c, int width, int height) {
  const double phi = kTwoPi * c.u / width - kPi;
  const double theta = std::clamp(kPi * c.v / height, 0.0, kPi);
  return direction_from_angles(theta, phi);
}

LatLongCoord latlong_coord_from_direction(Vec3 d, int width, int height) {
  const SphericalAngles a = angles_from_direction(d);
  double u = (a.phi + kPi) * width / kTwoPi;
  // phi = +pi (the -z seam seen from +x) is the same meridian as phi = -pi: u = 0.
  if (u >= width) u -= width;
  if (u < 0.0) u += width;
  if (u >= width) u = 0.0;  // -tiny + width rounding up to width
  return {u, a.theta * height / kPi};
}

Vec3 latlong_pixel_direction(int i, int j, int width, int height) {
  return direction_from_latlong_coord({i + 0.5, j + 0.5}, width, height);
}

LatLongPixel latlong_pixel_from_direction(Vec3 d, int width, int height) {
  const LatLongCoord c = latlong_coord_from_direction(d, width, height);
  const int i = std::clamp(static_cast<int>(std::floor(c.u)), 0, width - 1);
  const int j = std::clamp(static_cast<int>(std::floor(c.v)), 0, height - 1);
  return {i, j};
}

double latlong_pixel_solid_angle(int j, int width, int height) {
  const double t0 = kPi * j / height;
  const double t1 = kPi * (j + 1) / height;
  return (std::cos(t0) - std::cos(t1)) * kTwoPi / width;
}

double latlong_pixel_solid_angle_midpoint(int j, int width, int height) {
  const double theta = kPi * (j + 0.5) / height;
  return std::sin(theta) * (kTwoPi / width) * (kPi / height);
}

std::vector<double> latlong_row_solid_angles(int width, int height) {
  std::vector<double> rows(static_cast<std::size_t>(std::max(height, 0)));
  for (int j = 0; j < height; ++j) rows[j] = latlong_pixel_solid_angle(j, width, height);
  return rows;
}

std::vector<double> latlong_energy(const Image& map) {
  std::vector<double> energy(static_cast<std::size_t>(std::max(map.channels, 0)), 0.0);
  if (map.empty()) return energy;
  const std::vector<double> rows = latlong_row_solid_angles(map.width, map.height);
  std::vector<double> row_sum(energy.size());
  for (int j = 0; j < map.height; ++j) {
    std::fill(row_sum.begin(), row_sum.end(), 0.0);
    const float* p = map.pixel(0, j);
    for (int i = 0; i < map.width; ++i)
      for (int c = 0; c < map.channels; ++c) row_sum[c] += *p++;
    for (int c = 0; c < map.channels; ++c) energy[c] += row_sum[c] * rows[j];
  }
  return energy;
}

void sample_latlong_at(const Image& map, LatLongCoord c, float* out) {
  assert(!map.empty());
  const LinearTap tx = circular_tap(c.u - 0.5, map.width);
  const LinearTap ty = clamped_tap(c.v - 0.5, map.height);
  const float* p00 = map.pixel(tx.i0, ty.i0);
  const float* p10 = map.pixel(tx.i1, ty.i0);
  const float* p01 = map.pixel(tx.i0, ty.i1);
  const float* p11 = map.pixel(tx.i1, ty.i1);
  const double w00 = (1 - tx.f) * (1 - ty.f), w10 = tx.f * (1 - ty.f);
  const double w01 = (1 - tx.f) * ty.f, w11 = tx.f * ty.f;
  for (int k = 0; k < map.channels; ++k)
    out[k] = static_cast<float>(w00 * p00[k] + w10 * p10[k] + w01 * p01[k] + w11 * p11[k]);
}

void sample_latlong(const Image& map, Vec3 d, float* out) {
  sample_latlong_at(map, latlong_coord_from_direction(d, map.width, map.height), out);
}

Image rotate_latlong_y(const Image& map, double angle) {
  Image out(map.width, map.height, map.channels);
  out.attributes = map.attributes;
  if (map.empty()) return out;
  const int w = map.width;
  // Output column i (centre u = i + 0.5) reads the source at u - shift, shift = a W / 2 pi.
  double shift = std::fmod(angle * w / kTwoPi, static_cast<double>(w));
  // Snap shifts within rounding of a whole pixel, so integer shifts are exact copies.
  const double nearest = std::round(shift);
  if (std::abs(shift - nearest) < 1e-9) shift = nearest;
  const double back = -shift;
  const double fl = std::floor(back);
  const double f = back - fl;
  const auto k = static_cast<long long>(fl);
  for (int j = 0; j < map.height; ++j) {
    for (int i = 0; i < w; ++i) {
      const float* a = map.pixel(wrap_column(i + k, w), j);
      const float* b = map.pixel(wrap_column(i + k + 1, w), j);
      float* o = out.pixel(i, j);
      for (int c = 0; c < map.channels; ++c)
        o[c] = static_cast<float>((1.0 - f) * a[c] + f * static_cast<double>(b[c]));
    }
  }
  return out;
}

namespace {

// Horizontal pass: map (W0 x H) -> (W1 x H). Box (exact overlap lengths) when shrinking or
// equal, circular linear interpolation when growing.
Image resample_columns(const Image& in, int w1) {
  const int w0 = in.width;
  const int ch = in.channels;
  Image out(w1, in.height, ch);
  std::vector<double> acc(static_cast<std::size_t>(ch));
  if (w1 <= w0) {
    const double scale = static_cast<double>(w0) / w1;  // source pixels per target pixel
    for (int j = 0; j < in.height; ++j) {
      for (int i = 0; i < w1; ++i) {
        const double x0 = i * scale;
        const double x1 = (i + 1) * scale;
        std::fill(acc.begin(), acc.end(), 0.0);
        const int s_begin = static_cast<int>(std::floor(x0));
        const int s_end = std::min(static_cast<int>(std::ceil(x1)), w0);
        for (int s = s_begin; s < s_end; ++s) {
          const double overlap = std::min<double>(s + 1, x1) - std::max<double>(s, x0);
          if (overlap <= 0.0) continue;
          const float* p = in.pixel(s, j);
          for (int c = 0; c < ch; ++c) acc[c] += overlap * p[c];
        }
        float* o = out.pixel(i, j);
        for (int c = 0; c < ch; ++c) o[c] = static_cast<float>(acc[c] / scale);
      }
    }
  } else {
    for (int i = 0; i < w1; ++i) {
      const LinearTap t = circular_tap((i + 0.5) * w0 / w1 - 0.5, w0);
      for (int j = 0; j < in.height; ++j) {
        const float* a = in.pixel(t.i0, j);
        const float* b = in.pixel(t.i1, j);
        float* o = out.pixel(i, j);
        for (int c = 0; c < ch; ++c)
          o[c] = static_cast<float>((1.0 - t.f) * a[c] + t.f * static_cast<double>(b[c]));
      }
    }
  }
  return out;
}

// Vertical pass: (W x H0) -> (W x H1). Box weighted by exact solid angle (overlap in
// cos theta) when shrinking or equal, clamped linear interpolation when growing.
Image resample_rows(const Image& in, int h1) {
  const int h0 = in.height;
  const int w = in.width;
  const int ch = in.channels;
  Image out(w, h1, ch);
  const std::size_t row_len = static_cast<std::size_t>(w) * ch;
  std::vector<double> acc(row_len);
  for (int j = 0; j < h1; ++j) {
    std::fill(acc.begin(), acc.end(), 0.0);
    if (h1 <= h0) {
      const double t0 = kPi * j / h1;
      const double t1 = kPi * (j + 1) / h1;
      const double target = std::cos(t0) - std::cos(t1);
      const auto s_begin = static_cast<int>(std::floor(static_cast<double>(j) * h0 / h1));
      const int s_end =
          std::min(static_cast<int>(std::ceil(static_cast<double>(j + 1) * h0 / h1)), h0);
      for (int s = std::max(s_begin, 0); s < s_end; ++s) {
        const double a = std::max(t0, kPi * s / h0);
        const double b = std::min(t1, kPi * (s + 1) / h0);
        if (b <= a) continue;
        const double weight = (std::cos(a) - std::cos(b)) / target;
        const float* p = in.pixel(0, s);
        for (std::size_t k = 0; k < row_len; ++k) acc[k] += weight * p[k];
      }
    } else {
      const LinearTap t = clamped_tap((j + 0.5) * h0 / h1 - 0.5, h0);
      const float* a = in.pixel(0, t.i0);
      const float* b = in.pixel(0, t.i1);
      for (std::size_t k = 0; k < row_len; ++k) acc[k] = (1.0 - t.f) * a[k] + t.f * b[k];
    }
    float* o = out.pixel(0, j);
    for (std::size_t k = 0; k < row_len; ++k) o[k] = static_cast<float>(acc[k]);
  }
  return out;
}

}  // namespace

Image resample_latlong(const Image& map, int width, int height) {
  assert(width >= 1 && height >= 1);
  if (map.empty()) return Image(width, height, map.channels);
  Image out = resample_rows(resample_columns(map, width), height);
  out.attributes = map.attributes;
  const std::vector<double> before = latlong_energy(map);
  const std::vector<double> after = latlong_energy(out);
  for (int c = 0; c < out.channels; ++c) {
    if (!(before[c] > 0.0 && after[c] > 0.0)) continue;
    const double k = before[c] / after[c];
    for (std::size_t p = c; p < out.data.size(); p += out.channels)
      out.data[p] = static_cast<float>(out.data[p] * k);
  }
  return out;
}

}  // namespace relight::math
