#include "math/response_solve.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#include "math/nnls.h"

namespace relight::math {

void ResponseSamples::add_point(std::span<const std::uint8_t> codes,
                                std::span<const double> log_t) {
  assert(codes.size() == log_t.size());
  code.insert(code.end(), codes.begin(), codes.end());
  log_exposure.insert(log_exposure.end(), log_t.begin(), log_t.end());
  start.push_back(static_cast<std::uint32_t>(code.size()));
}

double ResponseSamples::weight(int z) const {
  if (z <= low || z >= high) return 0.0;
  const double mid = 0.5 * (low + high), half = 0.5 * (high - low);
  return 1.0 - std::abs(z - mid) / half;
}

ResponseSamples ResponseSamples::half(int part) const {
  ResponseSamples h;
  h.low = low;
  h.high = high;
  for (std::size_t i = static_cast<std::size_t>(part); i < points(); i += 2) {
    const std::size_t a = start[i], b = start[i + 1];
    h.add_point({code.data() + a, b - a}, {log_exposure.data() + a, b - a});
  }
  return h;
}

void normalise_log_response(std::vector<double>& g) {
  g.resize(256, 0.0);
  int first = -1, last = -1;
  for (int z = 0; z < 256; ++z)
    if (std::isfinite(g[static_cast<std::size_t>(z)])) {
      if (first < 0) first = z;
      last = z;
    }
  if (first < 0) {
    for (int z = 0; z < 256; ++z) g[static_cast<std::size_t>(z)] = std::log((z + 0.5) / 128.5);
    return;
  }
  // Gaps inside are bridged linearly; codes below the first finite one fall like a linear
  // sensor towards 0, codes above the last one stay at it.
  for (int z = first + 1; z <= last; ++z) {
    if (std::isfinite(g[static_cast<std::size_t>(z)])) continue;
    int n = z + 1;
    while (!std::isfinite(g[static_cast<std::size_t>(n)])) ++n;
    const double a = g[static_cast<std::size_t>(z - 1)], b = g[static_cast<std::size_t>(n)];
    for (int k = z; k < n; ++k)
      g[static_cast<std::size_t>(k)] = a + (b - a) * (k - z + 1) / (n - z + 1);
    z = n;
  }
  for (int z = 0; z < first; ++z)
    g[static_cast<std::size_t>(z)] =
        g[static_cast<std::size_t>(first)] + std::log((z + 0.5) / (first + 0.5));
  for (int z = last + 1; z < 256; ++z)
    g[static_cast<std::size_t>(z)] = g[static_cast<std::size_t>(last)];
  for (std::size_t z = 1; z < 256; ++z) g[z] = std::max(g[z], g[z - 1]);
  const double shift = g[128];
  for (double& v : g) v -= shift;
}

std::vector<double> solve_debevec_malik(const ResponseSamples& s, double lambda) {
  constexpr std::size_t n = 256;
  std::vector<double> a(n * n, 0.0), b(n, 0.0);
  std::vector<double> v(n, 0.0);
  std::vector<std::size_t> touched;
  for (std::size_t i = 0; i < s.points(); ++i) {
    // Schur complement of point i's log radiance: sum_j w_j^2 (a_j - mean)^2 with
    // a_j = g(z_j) - l_j adds diag(w^2) - v v^T / W to the matrix and the matching rhs.
    double big_w = 0.0, big_l = 0.0;
    touched.clear();
    for (std::size_t o = s.start[i]; o < s.start[i + 1]; ++o) {
      const int z = s.code[o];
      const double w = s.weight(z), w2 = w * w;
      if (w2 <= 0.0) continue;
      const auto zi = static_cast<std::size_t>(z);
      if (v[zi] == 0.0) touched.push_back(zi);
      v[zi] += w2;
      a[zi * n + zi] += w2;
      b[zi] += w2 * s.log_exposure[o];
      big_w += w2;
      big_l += w2 * s.log_exposure[o];
    }
    if (big_w > 0.0) {
      for (std::size_t p : touched) {
        b[p] -= big_l * v[p] / big_w;
        for (std::size_t q : touched) a[p * n + q] -= v[p] * v[q] / big_w;
      }
    }
    for (std::size_t p : touched) v[p] = 0.0;
  }
  for (int z = 1; z < 255; ++z) {
    // The smoothness weight keeps a floor so the curve continues smoothly past the clipping
    // levels, where no data row constrains it.
    const double w = lambda * std::max(s.weight(z), 1.0 / 128.0);
    const std::size_t idx[3] = {static_cast<std::size_t>(z - 1), static_cast<std::size_t>(z),
                                static_cast<std::size_t>(z + 1)};
    const double coef[3] = {w, -2.0 * w, w};
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) a[idx[p] * n + idx[q]] += coef[p] * coef[q];
  }
  a[128 * n + 128] += 1.0;  // g(128) = 0
  double max_diag = 0.0;
  for (std::size_t i = 0; i < n; ++i) max_diag = std::max(max_diag, a[i * n + i]);
  const double ridge = 1e-10 * std::max(max_diag, 1.0);
  for (std::size_t i = 0; i < n; ++i) a[i * n + i] += ridge;
  std::vector<double> x;
  std::vector<double> g(n, std::nan(""));
  if (cholesky_solve(a, b, static_cast<int>(n), x, 1e-15))
    for (std::size_t z = 0; z < n; ++z) g[z] = x[z];
  normalise_log_response(g);
  return g;
}

std::vector<double> solve_robertson(const ResponseSamples& s, int iterations) {
  std::vector<double> x(256);
  for (int z = 0; z < 256; ++z) x[static_cast<std::size_t>(z)] = (z + 0.5) / 128.5;
  std::vector<double> t(s.log_exposure.size());
  for (std::size_t o = 0; o < t.size(); ++o) t[o] = std::exp(s.log_exposure[o]);
  std::vector<double> e(s.points(), 0.0), sum(256), count(256);
  for (int it = 0; it < std::max(iterations, 1); ++it) {
    for (std::size_t i = 0; i < s.points(); ++i) {
      double num = 0.0, den = 0.0;
      for (std::size_t o = s.start[i]; o < s.start[i + 1]; ++o) {
        const double w = s.weight(s.code[o]);
        num += w * t[o] * x[s.code[o]];
        den += w * t[o] * t[o];
      }
      e[i] = den > 0.0 ? num / den : -1.0;  // -1: a point no observation weighs
    }
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(count.begin(), count.end(), 0.0);
    for (std::size_t i = 0; i < s.points(); ++i) {
      if (e[i] < 0.0) continue;
      for (std::size_t o = s.start[i]; o < s.start[i + 1]; ++o) {
        sum[s.code[o]] += t[o] * e[i];
        count[s.code[o]] += 1.0;
      }
    }
    // Codes no point was seen with are bridged from their neighbours (in log), never left at
    // the starting guess.
    std::vector<double> g(256, std::nan(""));
    for (std::size_t z = 0; z < 256; ++z)
      if (count[z] > 0.0 && sum[z] > 0.0) g[z] = std::log(sum[z] / count[z]);
    normalise_log_response(g);
    for (std::size_t z = 0; z < 256; ++z) x[z] = std::exp(g[z]);
  }
  std::vector<double> g(256);
  for (std::size_t z = 0; z < 256; ++z) g[z] = std::log(x[z]);
  normalise_log_response(g);
  return g;
}

std::vector<double> solve_mitsunaga_nayar(const ResponseSamples& s, int degree) {
  const int nd = std::clamp(degree, 1, 9);
  const auto nu = static_cast<std::size_t>(nd);
  // f(M) = M^N + sum_{n<N} c_n (M^n - M^N), so f(1) = 1; pairs of consecutive exposures of a
  // point give f(M_q) - R f(M_q') = 0 with R = t_q / t_q'. The rows are reweighted by the
  // previous fit's 1 / f(M_q')^2 (three rounds), so dark pairs count by their relative error
  // as bright ones do, not by their tiny absolute one.
  auto basis = [&](double m, std::vector<double>& out, double& top) {
    top = std::pow(m, nd);
    for (std::size_t k = 0; k < nu; ++k) out[k] = std::pow(m, static_cast<double>(k)) - top;
  };
  auto eval = [&](const std::vector<double>& c, double m) {
    std::vector<double> b(nu);
    double top = 0.0;
    basis(m, b, top);
    double f = top;
    for (std::size_t k = 0; k < nu; ++k) f += c[k] * b[k];
    return f;
  };
  struct Pair {
    double mp, mq, r, w;
  };
  std::vector<Pair> pairs;
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < s.points(); ++i) {
    order.resize(s.start[i + 1] - s.start[i]);
    std::iota(order.begin(), order.end(), std::size_t{s.start[i]});
    std::sort(order.begin(), order.end(),
              [&](std::size_t p, std::size_t q) { return s.log_exposure[p] < s.log_exposure[q]; });
    for (std::size_t k = 0; k + 1 < order.size(); ++k) {
      const std::size_t p = order[k], q = order[k + 1];
      const double w = std::min(s.weight(s.code[p]), s.weight(s.code[q]));
      if (w > 0.0)
        pairs.push_back({s.code[p] / 255.0, s.code[q] / 255.0,
                         std::exp(s.log_exposure[p] - s.log_exposure[q]), w});
    }
  }
  std::vector<double> c(nu, 0.0), ata(nu * nu), atb(nu), row(nu), ba(nu), bb(nu);
  for (int round = 0; round < 3; ++round) {
    std::fill(ata.begin(), ata.end(), 0.0);
    std::fill(atb.begin(), atb.end(), 0.0);
    for (const Pair& pr : pairs) {
      double w = pr.w;
      if (round > 0) w /= std::pow(std::max(eval(c, pr.mq), 1e-4), 2.0);
      double ta = 0.0, tb = 0.0;
      basis(pr.mp, ba, ta);
      basis(pr.mq, bb, tb);
      const double rhs = -(ta - pr.r * tb);
      for (std::size_t a = 0; a < nu; ++a) row[a] = ba[a] - pr.r * bb[a];
      for (std::size_t a = 0; a < nu; ++a) {
        atb[a] += w * row[a] * rhs;
        for (std::size_t b = 0; b < nu; ++b) ata[a * nu + b] += w * row[a] * row[b];
      }
    }
    double md = 0.0;
    for (std::size_t a = 0; a < nu; ++a) md = std::max(md, ata[a * nu + a]);
    for (std::size_t a = 0; a < nu; ++a) ata[a * nu + a] += 1e-12 * std::max(md, 1.0);
    std::vector<double> next;
    if (!cholesky_solve(ata, atb, nd, next, 1e-15)) break;
    c = next;
  }
  std::vector<double> g(256, std::nan(""));
  for (int z = 0; z < 256; ++z) {
    const double f = eval(c, z / 255.0);
    if (f > 0.0 && std::isfinite(f)) g[static_cast<std::size_t>(z)] = std::log(f);
  }
  // Codes below the first rise of f are meaningless for a polynomial fitted on ratios.
  normalise_log_response(g);
  return g;
}

double response_residual_stops(const ResponseSamples& s, std::span<const double> g) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < s.points(); ++i) {
    double sw = 0.0, su = 0.0;
    int n = 0;
    for (std::size_t o = s.start[i]; o < s.start[i + 1]; ++o) {
      const double w = s.weight(s.code[o]);
      if (w <= 0.0) continue;
      sw += w;
      su += w * (g[s.code[o]] - s.log_exposure[o]);
      ++n;
    }
    if (n < 2) continue;
    const double u = su / sw;
    for (std::size_t o = s.start[i]; o < s.start[i + 1]; ++o) {
      const double w = s.weight(s.code[o]);
      if (w <= 0.0) continue;
      const double r = g[s.code[o]] - s.log_exposure[o] - u;
      num += w * r * r;
      den += w;
    }
  }
  return den > 0.0 ? std::sqrt(num / den) / std::log(2.0) : 0.0;
}

std::vector<double> solve_debevec_malik(std::span<const std::uint8_t> codes, int pixels,
                                        std::span<const double> log_exposures, double lambda) {
  const std::size_t images = log_exposures.size();
  assert(codes.size() == static_cast<std::size_t>(pixels) * images);
  ResponseSamples s;
  for (std::size_t i = 0; i < static_cast<std::size_t>(pixels); ++i)
    s.add_point(codes.subspan(i * images, images), log_exposures);
  return solve_debevec_malik(s, lambda);
}

}  // namespace relight::math
