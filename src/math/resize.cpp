#include "math/resize.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace relight::math {
namespace {

/// One output sample of a 1-D box filter: the input indices [first, first + weights.size())
/// and their weights (overlap lengths over the footprint length; they sum to 1).
struct Footprint {
  int first = 0;
  std::vector<double> weights;
};

std::vector<Footprint> box_footprints(int in, int out) {
  assert(in >= 1 && out >= 1);
  std::vector<Footprint> f(static_cast<std::size_t>(out));
  const double step = static_cast<double>(in) / out;
  for (int x = 0; x < out; ++x) {
    // Exact integer bounds where possible: [x in / out, (x + 1) in / out).
    const double a = static_cast<double>(x) * in / out;
    const double b = static_cast<double>(x + 1) * in / out;
    const int i0 = std::clamp(static_cast<int>(std::floor(a)), 0, in - 1);
    const int i1 = std::clamp(static_cast<int>(std::ceil(b)), i0 + 1, in);
    Footprint& fp = f[static_cast<std::size_t>(x)];
    fp.first = i0;
    for (int i = i0; i < i1; ++i) {
      const double overlap = std::min<double>(b, i + 1) - std::max<double>(a, i);
      fp.weights.push_back(std::max(0.0, overlap) / step);
    }
  }
  return f;
}

}  // namespace

int scaled_extent(int n, double scale) {
  assert(n >= 1 && scale > 0 && scale <= 1);
  if (scale == 1.0) return n;
  return std::max(1, static_cast<int>(std::lround(n * scale)));
}

Image resize_area(const Image& image, int width, int height) {
  assert(width >= 1 && height >= 1 && !image.empty());
  if (image.width == width && image.height == height) return image;
  const int c = image.channels;
  const auto fx = box_footprints(image.width, width);
  const auto fy = box_footprints(image.height, height);
  // Rows first (image.height rows of `width` pixels), in double, then columns.
  std::vector<double> rows(static_cast<std::size_t>(width) * image.height * c, 0.0);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < width; ++x) {
      const Footprint& f = fx[static_cast<std::size_t>(x)];
      double* dst = rows.data() + (static_cast<std::size_t>(y) * width + x) * c;
      for (std::size_t k = 0; k < f.weights.size(); ++k) {
        const float* src = image.pixel(f.first + static_cast<int>(k), y);
        for (int ch = 0; ch < c; ++ch) dst[ch] += f.weights[k] * src[ch];
      }
    }
  Image out(width, height, c);
  out.attributes = image.attributes;
  std::vector<double> acc(static_cast<std::size_t>(c));
  for (int y = 0; y < height; ++y) {
    const Footprint& f = fy[static_cast<std::size_t>(y)];
    for (int x = 0; x < width; ++x) {
      std::fill(acc.begin(), acc.end(), 0.0);
      for (std::size_t k = 0; k < f.weights.size(); ++k) {
        const double* src = rows.data() + ((f.first + static_cast<std::size_t>(k)) * width + x) * c;
        for (int ch = 0; ch < c; ++ch) acc[static_cast<std::size_t>(ch)] += f.weights[k] * src[ch];
      }
      float* dst = out.pixel(x, y);
      for (int ch = 0; ch < c; ++ch)
        dst[ch] = static_cast<float>(acc[static_cast<std::size_t>(ch)]);
    }
  }
  return out;
}

Image scale_area(const Image& image, double scale) {
  assert(scale > 0 && scale <= 1);
  if (scale == 1.0) return image;
  return resize_area(image, scaled_extent(image.width, scale), scaled_extent(image.height, scale));
}

Image resize_bilinear(const Image& image, int width, int height) {
  assert(width >= 1 && height >= 1 && !image.empty());
  if (image.width == width && image.height == height) return image;
  struct Tap {
    int i0, i1;
    double t;
  };
  auto taps = [](int in, int out) {
    std::vector<Tap> v(static_cast<std::size_t>(out));
    for (int x = 0; x < out; ++x) {
      const double u = std::clamp((x + 0.5) * in / out - 0.5, 0.0, static_cast<double>(in - 1));
      const int i0 = static_cast<int>(std::floor(u));
      v[static_cast<std::size_t>(x)] = {i0, std::min(i0 + 1, in - 1), u - i0};
    }
    return v;
  };
  const auto tx = taps(image.width, width);
  const auto ty = taps(image.height, height);
  const int c = image.channels;
  Image out(width, height, c);
  out.attributes = image.attributes;
  for (int y = 0; y < height; ++y) {
    const Tap& b = ty[static_cast<std::size_t>(y)];
    for (int x = 0; x < width; ++x) {
      const Tap& a = tx[static_cast<std::size_t>(x)];
      const float* p00 = image.pixel(a.i0, b.i0);
      const float* p10 = image.pixel(a.i1, b.i0);
      const float* p01 = image.pixel(a.i0, b.i1);
      const float* p11 = image.pixel(a.i1, b.i1);
      float* dst = out.pixel(x, y);
      for (int ch = 0; ch < c; ++ch) {
        const double top = p00[ch] + a.t * (p10[ch] - p00[ch]);
        const double bottom = p01[ch] + a.t * (p11[ch] - p01[ch]);
        dst[ch] = static_cast<float>(top + b.t * (bottom - top));
      }
    }
  }
  return out;
}

}  // namespace relight::math
