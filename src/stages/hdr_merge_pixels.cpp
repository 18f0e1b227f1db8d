// merge_hdr: eq. 2.1 in one pass per bracket, brackets in increasing exposure order, over
// 65536-entry tables of weight and log (or linear) value per channel, threaded over rows.
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "base/error.h"
#include "base/parallel.h"
#include "stages/hdr_merge.h"

namespace relight::stages {

namespace {

constexpr int kLut = 65536;

int colour_channels(const Image& im) { return im.channels >= 3 ? 3 : 1; }

void check_brackets(std::span<const HdrBracket> brackets, const HdrMergeOptions& options) {
  if (brackets.empty()) fail("hdr_merge: no brackets were given; expected at least one image");
  if (brackets.size() > 32) fail("hdr_merge: {} brackets; at most 32 are merged", brackets.size());
  const Image& first = *brackets[0].image;
  for (std::size_t k = 0; k < brackets.size(); ++k) {
    const Image& im = *brackets[k].image;
    if (im.empty()) fail("hdr_merge: bracket {} is an empty image", k);
    if (!im.same_size(first) || im.channels != first.channels)
      fail("hdr_merge: bracket {} is {}x{} with {} channels; bracket 0 is {}x{} with {}", k,
           im.width, im.height, im.channels, first.width, first.height, first.channels);
    const double e = brackets[k].exposure;
    if (!(e > 0.0) || !std::isfinite(e))
      fail("hdr_merge: bracket {} has exposure {}; expected a positive finite value", k, e);
  }
  if (options.valid_mask != nullptr && !options.valid_mask->same_size(first))
    fail("hdr_merge: the valid-pixel mask is {}x{}; the brackets are {}x{}",
         options.valid_mask->width, options.valid_mask->height, first.width, first.height);
  if (!(options.low >= 0.0 && options.low < options.high && options.high <= 1.0))
    fail("hdr_merge: thresholds must satisfy 0 <= low < high <= 1, found low {} high {}",
         options.low, options.high);
  if (!options.shifts.empty() && options.shifts.size() != brackets.size())
    fail("hdr_merge: {} shifts for {} brackets", options.shifts.size(), brackets.size());
  if (options.ghosts != nullptr && options.ghosts->size() != first.pixel_count())
    fail("hdr_merge: the ghost map has {} pixels; the brackets have {}", options.ghosts->size(),
         first.pixel_count());
}

// Weight and value (log or linear, before the exposure) per 16-bit code and channel.
struct Tables {
  std::vector<float> wv;        // (weight, value) pairs, kLut per channel, channel-major
  std::vector<float> fallback;  // linear value, for pixels no bracket weighs
};

// The noise factor of channel c's weights at 256 points z = k / 255: min(1, (s_ref / s(z))^p)
// with s = d ln X / dz (central differences two codes wide on the response) and s_ref its
// median over the unclipped codes. Where one code step is a large step in log radiance (the
// dark codes of a gamma curve, the toe and shoulder of a film curve) an observation's log
// value is that much noisier (quantisation and sensor noise are about constant in codes), so
// its weight falls as 1 / s^p; elsewhere the hat alone.
std::vector<double> noise_factor(const HdrMergeOptions& o, int c) {
  constexpr int kCodes = 256;
  std::vector<double> slope(kCodes, 0.0), factor(kCodes, 1.0);
  if (o.noise_power <= 0.0) return factor;
  const double h = 2.0 / 255.0;
  std::vector<double> inside;
  for (int k = 0; k < kCodes; ++k) {
    const double z = k / 255.0, a = std::max(0.0, z - h), b = std::min(1.0, z + h);
    const double la = std::log(o.response.linear(a, c)), lb = std::log(o.response.linear(b, c));
    slope[static_cast<std::size_t>(k)] =
        std::isfinite(la) && std::isfinite(lb) ? (lb - la) / (b - a)
                                               : std::numeric_limits<double>::infinity();
    if (z > o.low && z < o.high) inside.push_back(slope[static_cast<std::size_t>(k)]);
  }
  if (inside.empty()) return factor;
  std::nth_element(inside.begin(), inside.begin() + static_cast<std::ptrdiff_t>(inside.size() / 2),
                   inside.end());
  const double ref = inside[inside.size() / 2];
  if (!(ref > 0.0) || !std::isfinite(ref)) return factor;
  for (int k = 0; k < kCodes; ++k) {
    const double s = slope[static_cast<std::size_t>(k)];
    factor[static_cast<std::size_t>(k)] = s > ref ? std::pow(ref / s, o.noise_power) : 1.0;
  }
  return factor;
}

Tables make_tables(const HdrMergeOptions& o, int ch) {
  Tables t;
  const auto n = static_cast<std::size_t>(kLut) * static_cast<std::size_t>(ch);
  t.wv.resize(2 * n);
  t.fallback.resize(n);
  for (int c = 0; c < ch; ++c) {
    const std::vector<double> factor = noise_factor(o, c);
    for (int i = 0; i < kLut; ++i) {
      const double z = i / static_cast<double>(kLut - 1);
      const double lin = o.response.linear(z, c);
      // The factor between its 256 points, linearly.
      const double fz = z * 255.0;
      const int k0 = std::min(254, static_cast<int>(fz));
      const double f = factor[static_cast<std::size_t>(k0)] +
                       (fz - k0) * (factor[static_cast<std::size_t>(k0 + 1)] -
                                    factor[static_cast<std::size_t>(k0)]);
      double w = math::hat_weight(z, o.low, o.high) * f;
      if (!(lin > 0.0) || !std::isfinite(lin)) w = 0.0;
      const std::size_t k = static_cast<std::size_t>(c) * kLut + static_cast<std::size_t>(i);
      t.wv[2 * k] = static_cast<float>(w);
      t.wv[2 * k + 1] =
          w > 0.0 ? static_cast<float>(o.domain == HdrDomain::log ? std::log(lin) : lin) : 0.0f;
      t.fallback[k] = static_cast<float>(std::isfinite(lin) ? std::max(lin, 0.0) : 0.0);
    }
  }
  return t;
}

inline int lut_index(float z) {
  z = z >= 0.0f ? (z <= 1.0f ? z : 1.0f) : 0.0f;  // NaN -> 0
  return static_cast<int>(z * static_cast<float>(kLut - 1) + 0.5f);
}

// Per-pixel state bits while accumulating.
enum : std::uint8_t {
  kSeen = 8,       // some valid bracket was read
  kExcluded = 16,  // some bracket was left out (invalid, shifted out)
  kGhosted = 32,   // some bracket was left out as a ghost
};                 // bits 0..2: channel c was clipped in the first (shortest) valid bracket

bool marker(const float* px, const HdrMergeOptions& o) {
  const auto& c = *o.invalid_colour;
  constexpr float tol = 0.5f / 255.0f;
  return std::abs(px[0] - c[0]) <= tol && std::abs(px[1] - c[1]) <= tol &&
         std::abs(px[2] - c[2]) <= tol;
}

struct Accumulator {
  int w = 0, h = 0, ch = 0;
  std::vector<float> sum_w;       // ch per pixel
  std::vector<std::uint8_t> state;
  HdrMergeResult r;               // radiance holds the weighted sums (or the fallback value)
};

void add_bracket(Accumulator& acc, const Image& im, double exposure, double exposure_factor, int k,
                 const Tables& t, const HdrMergeOptions& o) {
  const auto tf = static_cast<float>(exposure_factor);
  const int dx = o.shifts.empty() ? 0 : o.shifts[static_cast<std::size_t>(k)][0];
  const int dy = o.shifts.empty() ? 0 : o.shifts[static_cast<std::size_t>(k)][1];
  const float shift = static_cast<float>(o.domain == HdrDomain::log ? std::log(exposure) : 0.0);
  const float scale = static_cast<float>(o.domain == HdrDomain::log ? 1.0 : 1.0 / exposure);
  const auto inv_t = static_cast<float>(1.0 / exposure);
  const float high = static_cast<float>(o.high);
  const bool check_marker = o.invalid_colour && im.channels >= 3;
  const int ch = acc.ch, ich = im.channels;
  const std::uint32_t bit = 1u << k;
  parallel_for(static_cast<std::size_t>(acc.h), 16, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
      const int sy = y - dy;
      for (int x = 0; x < acc.w; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * acc.w + x;
        std::uint8_t& st = acc.state[p];
        const int sx = x - dx;
        if (sx < 0 || sy < 0 || sx >= acc.w || sy >= acc.h) {
          st |= kExcluded;
          continue;
        }
        if (o.valid_mask != nullptr && o.valid_mask->data[p] <= 0.5f) continue;
        const float* px = im.data.data() +
                          (static_cast<std::size_t>(sy) * acc.w + sx) * static_cast<std::size_t>(ich);
        if (check_marker && marker(px, o)) {
          st |= kExcluded;
          continue;
        }
        if (o.ghosts != nullptr && ((*o.ghosts)[p] & bit) != 0) {
          st |= kGhosted;
          continue;
        }
        const bool first = (st & kSeen) == 0;
        st |= kSeen;
        float* sum = acc.r.radiance.data.data() + p * static_cast<std::size_t>(ch);
        float* sw = acc.sum_w.data() + p * static_cast<std::size_t>(ch);
        float least = FLT_MAX;  // this bracket's least channel weight (before the exposure)
        for (int c = 0; c < ch; ++c) {
          const std::size_t li = static_cast<std::size_t>(c) * kLut +
                                 static_cast<std::size_t>(lut_index(px[c]));
          least = std::min(least, t.wv[2 * li]);
          const float wt = t.wv[2 * li] * tf;
          if (wt > 0.0f) {
            if (sw[c] == 0.0f) sum[c] = 0.0f;  // drop the fallback held so far
            sum[c] += wt * (t.wv[2 * li + 1] - shift) * scale;
            sw[c] += wt;
          } else if (sw[c] == 0.0f) {
            // No weighted sample yet: hold the fallback (shortest if clipped there, else the
            // longest unclipped exposure).
            const bool clipped_first = (st & (1u << c)) != 0;
            if (first && px[c] >= high) {
              st |= static_cast<std::uint8_t>(1u << c);
              sum[c] = t.fallback[li] * inv_t;
            } else if (!clipped_first && px[c] < high) {
              sum[c] = t.fallback[li] * inv_t;
            }
          }
        }
        acc.r.confidence.data[p] += least;
      }
    }
  });
}

// One pixel's value, confidence and flags from its sums.
int finish_pixel(Accumulator& acc, std::size_t p, bool log_domain) {
  HdrMergeResult& r = acc.r;
  const int ch = acc.ch;
  const std::uint8_t st = acc.state[p];
  int flags = 0;
  if (st & kExcluded) flags |= kHdrExcluded;
  if (st & kGhosted) flags |= kHdrGhost;
  float* v = r.radiance.data.data() + p * static_cast<std::size_t>(ch);
  if ((st & kSeen) == 0) {
    flags |= kHdrInvalid | kHdrExcluded;
    for (int c = 0; c < ch; ++c) v[c] = 0.0f;
    r.confidence.data[p] = 0.0f;
  } else {
    for (int c = 0; c < ch; ++c) {
      const float sw = acc.sum_w[p * static_cast<std::size_t>(ch) + static_cast<std::size_t>(c)];
      float value = v[c];
      if (sw > 0.0f) {
        value = log_domain ? std::exp(value / sw) : value / sw;
      } else {
        flags |= (st & (1u << c)) ? kHdrSaturated : kHdrDark;
      }
      v[c] = std::isfinite(value) ? std::max(value, 0.0f) : (value > 0 ? FLT_MAX : 0.0f);
    }
    r.confidence.data[p] = std::min(1.0f, r.confidence.data[p]);
  }
  r.flags.data[p] = static_cast<float>(flags);
  return flags;
}

void finish(Accumulator& acc, const HdrMergeOptions& o) {
  const std::size_t n = acc.r.radiance.pixel_count();
  const bool log_domain = o.domain == HdrDomain::log;
  constexpr std::size_t kChunk = 1 << 16;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::array<std::size_t, 5>> counts(chunks, {0, 0, 0, 0, 0});
  parallel_for(chunks, 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c)
      for (std::size_t p = c * kChunk; p < std::min(n, (c + 1) * kChunk); ++p) {
        const int flags = finish_pixel(acc, p, log_domain);
        auto& k = counts[c];
        k[0] += (flags & kHdrSaturated) ? 1 : 0;
        k[1] += (flags & kHdrDark) ? 1 : 0;
        k[2] += (flags & kHdrExcluded) ? 1 : 0;
        k[3] += (flags & kHdrInvalid) ? 1 : 0;
        k[4] += (flags & kHdrGhost) ? 1 : 0;
      }
  });
  for (const auto& k : counts) {
    acc.r.saturated += k[0];
    acc.r.dark += k[1];
    acc.r.excluded += k[2];
    acc.r.invalid += k[3];
    acc.r.ghost += k[4];
  }
}

}  // namespace

nlohmann::json HdrMergeResult::summary() const {
  return {{"pixels", radiance.pixel_count()},
          {"saturated_everywhere", saturated},
          {"dark_everywhere", dark},
          {"some_bracket_excluded", excluded},
          {"invalid_everywhere", invalid},
          {"ghost", ghost}};
}

HdrMergeResult merge_hdr(std::span<const HdrBracket> brackets, const HdrMergeOptions& options) {
  check_brackets(brackets, options);
  const Image& first = *brackets[0].image;
  Accumulator acc;
  acc.w = first.width;
  acc.h = first.height;
  acc.ch = colour_channels(first);
  const std::size_t n = first.pixel_count();
  acc.sum_w.assign(n * static_cast<std::size_t>(acc.ch), 0.0f);
  acc.state.assign(n, 0);
  acc.r.radiance = Image(acc.w, acc.h, acc.ch, 0.0f);
  acc.r.confidence = Image(acc.w, acc.h, 1, 0.0f);
  acc.r.flags = Image(acc.w, acc.h, 1, 0.0f);
  const Tables tables = make_tables(options, acc.ch);
  std::vector<std::size_t> order(brackets.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return brackets[a].exposure < brackets[b].exposure;
  });
  // Each bracket's exposure factor (t / t_max)^q, kept above 1e-30: with q = 2 a bracket more
  // than 74 stops shorter than the longest would get a factor below the smallest float, 0, and
  // a pixel only it exposes would be left unweighted and flagged as clipped.
  const double t_max = brackets[order.back()].exposure;
  for (std::size_t k : order)
    add_bracket(acc, *brackets[k].image, brackets[k].exposure,
                options.exposure_power > 0.0
                    ? std::max(1e-30, std::pow(brackets[k].exposure / t_max,
                                               options.exposure_power))
                    : 1.0,
                static_cast<int>(k), tables, options);
  finish(acc, options);
  return std::move(acc.r);
}

}  // namespace relight::stages
