#include "math/mtb.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace relight::math {

namespace {

struct Grey {
  int w = 0, h = 0;
  std::vector<float> v;  // 8-bit code scale
};

Grey grey_of(const Image& im) {
  Grey g{im.width, im.height, std::vector<float>(im.pixel_count())};
  for (std::size_t p = 0; p < im.pixel_count(); ++p) {
    const float* px = im.data.data() + p * static_cast<std::size_t>(im.channels);
    const float y = im.channels >= 3 ? 0.299f * px[0] + 0.587f * px[1] + 0.114f * px[2] : px[0];
    g.v[p] = std::round(std::clamp(y, 0.0f, 1.0f) * 255.0f);
  }
  return g;
}

Grey half(const Grey& g) {
  Grey o{g.w / 2, g.h / 2, {}};
  o.v.resize(static_cast<std::size_t>(o.w) * o.h);
  for (int y = 0; y < o.h; ++y)
    for (int x = 0; x < o.w; ++x) {
      const std::size_t a = static_cast<std::size_t>(2 * y) * g.w + 2 * x;
      o.v[static_cast<std::size_t>(y) * o.w + x] =
          0.25f * (g.v[a] + g.v[a + 1] + g.v[a + g.w] + g.v[a + g.w + 1]);
    }
  return o;
}

struct Bitmaps {
  int w = 0, h = 0;
  std::vector<std::uint8_t> threshold, keep;
};

Bitmaps bitmaps(const Grey& g, int exclude) {
  // Median from a histogram of the rounded codes (as OpenCV), but of the pixels that are
  // neither black nor clipped when there are enough of them: a picture of an object on black
  // has its plain median at 0, where the bitmap holds no edge but the object's outline.
  std::vector<std::size_t> hist(256, 0);
  for (float v : g.v) ++hist[static_cast<std::size_t>(std::clamp(std::lround(v), 0L, 255L))];
  std::size_t lo = 0, hi = 255, total = 0;
  for (std::size_t z = static_cast<std::size_t>(exclude) + 1; z < 255 - static_cast<std::size_t>(exclude); ++z)
    total += hist[z];
  if (total < g.v.size() / 10) {
    lo = 0;
    total = g.v.size();
  } else {
    lo = static_cast<std::size_t>(exclude) + 1;
    hi = 254 - static_cast<std::size_t>(exclude);
  }
  std::size_t acc = 0;
  int median = static_cast<int>(lo);
  for (; median <= static_cast<int>(hi); ++median) {
    acc += hist[static_cast<std::size_t>(median)];
    if (acc >= total / 2) break;
  }
  Bitmaps b{g.w, g.h, std::vector<std::uint8_t>(g.v.size()), std::vector<std::uint8_t>(g.v.size())};
  for (std::size_t p = 0; p < g.v.size(); ++p) {
    const float v = g.v[p];
    b.threshold[p] = v > static_cast<float>(median) ? 1 : 0;
    b.keep[p] = std::abs(v - static_cast<float>(median)) > static_cast<float>(exclude) ? 1 : 0;
  }
  return b;
}

// Differing, kept bits between a and b read at (x - dx, y - dy); outside b counts as 0.
std::size_t mismatch(const Bitmaps& a, const Bitmaps& b, int dx, int dy) {
  std::size_t n = 0;
  for (int y = 0; y < a.h; ++y) {
    const int sy = y - dy;
    for (int x = 0; x < a.w; ++x) {
      const int sx = x - dx;
      const std::size_t p = static_cast<std::size_t>(y) * a.w + x;
      std::uint8_t t = 0, k = 0;
      if (sx >= 0 && sy >= 0 && sx < b.w && sy < b.h) {
        const std::size_t q = static_cast<std::size_t>(sy) * b.w + sx;
        t = b.threshold[q];
        k = b.keep[q];
      }
      n += static_cast<std::size_t>((a.threshold[p] ^ t) & a.keep[p] & k);
    }
  }
  return n;
}

}  // namespace

std::array<int, 2> mtb_shift(const Image& reference, const Image& moving, int max_bits,
                             int exclude) {
  // As OpenCV, but the coarsest level keeps at least 16 pixels on its short side (a 6 x 4 top
  // level of a small picture picks a shift at random).
  const int levels = std::min(
      {static_cast<int>(std::log2(std::max(reference.width, reference.height))) - 1,
       max_bits - 1,
       static_cast<int>(std::log2(std::max(std::min(reference.width, reference.height), 16) / 16.0))});
  std::vector<Grey> pa{grey_of(reference)}, pb{grey_of(moving)};
  for (int l = 1; l <= levels; ++l) {
    pa.push_back(half(pa.back()));
    pb.push_back(half(pb.back()));
  }
  int sx = 0, sy = 0;
  for (int l = std::max(levels, 0); l >= 0; --l) {
    sx *= 2;
    sy *= 2;
    const Bitmaps a = bitmaps(pa[static_cast<std::size_t>(l)], exclude);
    const Bitmaps b = bitmaps(pb[static_cast<std::size_t>(l)], exclude);
    // The current shift first, and only a strictly better one replaces it: a tie (no
    // information) never drifts to a corner.
    std::size_t best = mismatch(a, b, sx, sy);
    int bx = sx, by = sy;
    for (int i = -1; i <= 1; ++i)  // x outer, y inner, as OpenCV
      for (int j = -1; j <= 1; ++j) {
        const std::size_t e = mismatch(a, b, sx + i, sy + j);
        if (e < best) {
          best = e;
          bx = sx + i;
          by = sy + j;
        }
      }
    sx = bx;
    sy = by;
  }
  return {sx, sy};
}

}  // namespace relight::math
