#include "math/deghost.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "base/parallel.h"

namespace relight::math {

namespace {

constexpr int kLut = 65536;

inline int lut_index(float z) {
  z = z >= 0.0f ? (z <= 1.0f ? z : 1.0f) : 0.0f;
  return static_cast<int>(z * static_cast<float>(kLut - 1) + 0.5f);
}

}  // namespace

int reference_bracket(std::span<const double> exposures) {
  std::vector<std::size_t> order(exposures.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return exposures[a] < exposures[b]; });
  return order.empty() ? 0 : static_cast<int>(order[(order.size() - 1) / 2]);
}

GhostMap detect_ghosts(std::span<const Image* const> images, std::span<const double> exposures,
                       std::span<const std::array<int, 2>> shifts, const CameraResponse& response,
                       const GhostOptions& o) {
  GhostMap map;
  if (images.empty()) return map;
  const Image& f = *images[0];
  const int w = f.width, h = f.height, ch = f.channels >= 3 ? 3 : 1;
  const std::size_t nb = std::min<std::size_t>(images.size(), 32);
  map.reference = reference_bracket(exposures.first(nb));
  map.bits.assign(f.pixel_count(), 0);
  std::vector<float> lin(static_cast<std::size_t>(kLut) * ch), wt(lin.size());
  for (int c = 0; c < ch; ++c)
    for (int i = 0; i < kLut; ++i) {
      const double z = i / static_cast<double>(kLut - 1);
      lin[static_cast<std::size_t>(c) * kLut + i] = static_cast<float>(response.linear(z, c));
      wt[static_cast<std::size_t>(c) * kLut + i] = static_cast<float>(hat_weight(z, o.low, o.high));
    }
  // The band of linear values a well-exposed code spans, per channel.
  std::vector<float> band_lo(ch), band_hi(ch);
  for (int c = 0; c < ch; ++c) {
    const double span = o.high - o.low, m = 0.5 * (1.0 - o.well_exposed) * span;
    band_lo[c] = static_cast<float>(response.linear(o.low + m, c));
    band_hi[c] = static_cast<float>(response.linear(o.high - m, c));
  }
  std::vector<double> log_t(nb);
  for (std::size_t k = 0; k < nb; ++k) log_t[k] = std::log(exposures[k]);
  // Brackets by closeness in exposure to the reference (the anchor search order).
  std::vector<std::size_t> near(nb);
  std::iota(near.begin(), near.end(), std::size_t{0});
  const double lr = log_t[static_cast<std::size_t>(map.reference)];
  std::stable_sort(near.begin(), near.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(log_t[a] - lr) < std::abs(log_t[b] - lr);
  });
  const float thr = static_cast<float>(o.threshold_stops * std::log(2.0));
  std::vector<std::uint32_t> raw(f.pixel_count(), 0);
  parallel_for(static_cast<std::size_t>(h), 16, [&](std::size_t y0, std::size_t y1) {
    std::vector<const float*> px(nb);
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y)
      for (int x = 0; x < w; ++x) {
        for (std::size_t k = 0; k < nb; ++k) {
          const int dx = shifts.empty() ? 0 : shifts[k][0], dy = shifts.empty() ? 0 : shifts[k][1];
          const int sx = x - dx, sy = y - dy;
          px[k] = sx < 0 || sy < 0 || sx >= w || sy >= h ? nullptr : images[k]->pixel(sx, sy);
        }
        std::uint32_t bits = 0;
        for (int c = 0; c < ch; ++c) {
          const std::size_t base = static_cast<std::size_t>(c) * kLut;
          std::size_t anchor = nb;
          for (std::size_t k : near)
            if (px[k] && wt[base + lut_index(px[k][c])] > o.well_exposed) {
              anchor = k;
              break;
            }
          if (anchor == nb) continue;
          const float la = std::log(std::max(lin[base + lut_index(px[anchor][c])], 1e-30f)) -
                           static_cast<float>(log_t[anchor]);
          for (std::size_t k = 0; k < nb; ++k) {
            if (k == anchor || !px[k]) continue;
            const int li = lut_index(px[k][c]);
            const float lk = std::log(std::max(lin[base + li], 1e-30f)) - static_cast<float>(log_t[k]);
            const float pred = std::exp(la + static_cast<float>(log_t[k]));  // X anchor predicts
            bool ghost = false;
            if (wt[base + li] > o.well_exposed)
              ghost = std::abs(lk - la) > thr;
            else if (px[k][c] >= o.high || px[k][c] <= o.low)
              ghost = pred > band_lo[c] && pred < band_hi[c];
            if (ghost) bits |= 1u << k;
          }
        }
        raw[static_cast<std::size_t>(y) * w + x] = bits & ~(1u << map.reference);
      }
  });
  const int r = std::max(o.dilate, 0);
  parallel_for(static_cast<std::size_t>(h), 16, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y)
      for (int x = 0; x < w; ++x) {
        std::uint32_t b = 0;
        for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
          for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx)
            b |= raw[static_cast<std::size_t>(yy) * w + xx];
        map.bits[static_cast<std::size_t>(y) * w + x] = b;
      }
  });
  for (std::uint32_t b : map.bits) map.ghosted_pixels += b != 0 ? 1 : 0;
  return map;
}

}  // namespace relight::math
