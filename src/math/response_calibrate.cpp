#include "math/response_calibrate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "base/error.h"
#include "math/response_solve.h"

namespace relight::math {

namespace {

constexpr int kBins = 32;  // 8 codes each

int code_of(float v) { return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

struct SetScan {
  std::vector<std::size_t> order;  // images by increasing exposure
  int step = 1;                    // candidates on a grid of this spacing
};

bool marked_invalid(const Image& im, std::size_t p, const CalibrateOptions& o) {
  if (!o.invalid_colour || im.channels < 3) return false;
  const float* px = im.data.data() + p * static_cast<std::size_t>(im.channels);
  const auto& c = *o.invalid_colour;
  constexpr float tol = 0.5f / 255.0f;
  return std::abs(px[0] - c[0]) <= tol && std::abs(px[1] - c[1]) <= tol &&
         std::abs(px[2] - c[2]) <= tol;
}

// Largest code step to a 4-neighbour over every image and channel, counting only unclipped
// codes (an edge moves under sub-pixel shake and blurs differently per exposure).
int edge_score(const BracketSet& s, int x, int y, int ch, int lo, int hi) {
  const Image& f = *s.images[0];
  int worst = 0;
  const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
  for (const Image* im : s.images)
    for (int c = 0; c < ch; ++c) {
      const int z = code_of(im->at(x, y, c));
      if (z <= lo || z >= hi) continue;
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= f.width || ny[k] >= f.height) continue;
        const int zn = code_of(im->at(nx[k], ny[k], c));
        if (zn <= lo || zn >= hi) continue;
        worst = std::max(worst, std::abs(z - zn));
      }
    }
  return worst;
}

// A static point's codes never fall as the exposure grows (beyond noise); motion breaks that.
bool moves(const BracketSet& s, const SetScan& scan, std::size_t p, int ch) {
  constexpr int kTolerance = 6;
  for (int c = 0; c < ch; ++c) {
    int prev = -1;
    for (std::size_t k : scan.order) {
      const Image& im = *s.images[k];
      const int z = code_of(im.data[p * static_cast<std::size_t>(im.channels) +
                                    static_cast<std::size_t>(c)]);
      if (prev >= 0 && z < prev - kTolerance) return true;
      prev = std::max(prev, z);
    }
  }
  return false;
}

// Chooses the points of one set; appends their observations to samples[c].
void sample_set(const BracketSet& s, const CalibrateOptions& o, std::mt19937_64& rng,
                std::array<ResponseSamples, 3>& samples, Calibration& cal) {
  const Image& f = *s.images[0];
  const int ch = f.channels >= 3 ? 3 : 1;
  const int lo = code_of(static_cast<float>(o.low)), hi = code_of(static_cast<float>(o.high));
  SetScan scan;
  scan.order.resize(s.images.size());
  std::iota(scan.order.begin(), scan.order.end(), std::size_t{0});
  std::stable_sort(scan.order.begin(), scan.order.end(), [&](std::size_t a, std::size_t b) {
    return s.exposures[a] < s.exposures[b];
  });
  // At most ~250k candidates: a grid over big images.
  while (f.pixel_count() / static_cast<std::size_t>(scan.step * scan.step) > 250000) ++scan.step;
  struct Cand {
    std::size_t p;
    int edge;
  };
  std::vector<Cand> cands;
  for (int y = 0; y < f.height; y += scan.step)
    for (int x = 0; x < f.width; x += scan.step) {
      const std::size_t p = static_cast<std::size_t>(y) * f.width + x;
      if (s.valid_mask != nullptr && s.valid_mask->at(x, y, 0) <= 0.5f) continue;
      bool bad = false;
      for (const Image* im : s.images) bad = bad || marked_invalid(*im, p, o);
      if (bad) continue;
      if (moves(s, scan, p, ch)) {
        ++cal.rejected_motion;
        continue;
      }
      cands.push_back({p, edge_score(s, x, y, ch, lo, hi)});
    }
  if (cands.empty()) return;
  // Edges: above max(6 codes, the 40th percentile of the edge scores) are left out.
  std::vector<int> edges(cands.size());
  for (std::size_t i = 0; i < cands.size(); ++i) edges[i] = cands[i].edge;
  std::nth_element(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(edges.size() * 2 / 5),
                   edges.end());
  const int limit = std::max(6, edges[edges.size() * 2 / 5]);
  std::vector<std::size_t> flat;
  for (const Cand& c : cands) {
    if (c.edge <= limit)
      flat.push_back(c.p);
    else
      ++cal.rejected_edges;
  }
  std::shuffle(flat.begin(), flat.end(), rng);
  // Strata: (channel, image, 8-code bin); the first per_bin points of each after the shuffle.
  std::vector<int> filled(static_cast<std::size_t>(ch) * s.images.size() * kBins, 0);
  std::set<std::size_t> chosen;
  for (std::size_t p : flat) {
    bool wanted = false;
    for (std::size_t k = 0; k < s.images.size(); ++k)
      for (int c = 0; c < ch; ++c) {
        const Image& im = *s.images[k];
        const int z = code_of(im.data[p * static_cast<std::size_t>(im.channels) +
                                      static_cast<std::size_t>(c)]);
        if (z <= lo || z >= hi) continue;
        int& n = filled[(static_cast<std::size_t>(c) * s.images.size() + k) * kBins +
                        static_cast<std::size_t>(z * kBins / 256)];
        if (n < o.per_bin) {
          ++n;
          wanted = true;
        }
      }
    if (wanted) chosen.insert(p);
  }
  std::vector<double> log_t;
  for (std::size_t k : scan.order) log_t.push_back(std::log(s.exposures[k]));
  std::vector<std::uint8_t> codes(scan.order.size());
  for (std::size_t p : chosen)
    for (int c = 0; c < 3; ++c) {
      const int cc = std::min(c, ch - 1);
      for (std::size_t j = 0; j < scan.order.size(); ++j) {
        const Image& im = *s.images[scan.order[j]];
        codes[j] = static_cast<std::uint8_t>(code_of(
            im.data[p * static_cast<std::size_t>(im.channels) + static_cast<std::size_t>(cc)]));
      }
      samples[static_cast<std::size_t>(c)].add_point(codes, log_t);
    }
  cal.points += chosen.size();
}

std::vector<double> solve(const std::string& solver, int degree, const ResponseSamples& s,
                          const CalibrateOptions& o) {
  if (solver == "robertson") return solve_robertson(s);
  if (solver == "mitsunaga_nayar") return solve_mitsunaga_nayar(s, degree);
  return solve_debevec_malik(s, o.lambda);
}

// 2-fold held-out residual (stops), averaged over the channels.
double held_out(const std::string& solver, int degree, const std::array<ResponseSamples, 3>& s,
                int ch, const CalibrateOptions& o) {
  double total = 0.0;
  for (int c = 0; c < ch; ++c)
    for (int part = 0; part < 2; ++part) {
      const ResponseSamples fit = s[static_cast<std::size_t>(c)].half(part);
      const ResponseSamples test = s[static_cast<std::size_t>(c)].half(1 - part);
      total += response_residual_stops(test, solve(solver, degree, fit, o));
    }
  return total / (2.0 * ch);
}

// The step (in stops) when every set's exposures lie on one lattice of equal steps (each gap
// between its sorted exposures an integer multiple of the smallest gap of all sets, within 2%
// of it), or 0. On such a lattice a curve g + p(g), p periodic in ln of the step, fits every
// point exactly as well as g: the data leave that part of the curve free and no held-out
// residual can tell the curves apart.
double lattice_step_stops(std::span<const BracketSet> sets) {
  std::vector<double> gaps;
  for (const BracketSet& s : sets) {
    if (s.images.size() < 2) continue;
    std::vector<double> l;
    for (double e : s.exposures) l.push_back(std::log2(e));
    std::sort(l.begin(), l.end());
    for (std::size_t i = 1; i < l.size(); ++i)
      if (l[i] - l[i - 1] > 1e-9) gaps.push_back(l[i] - l[i - 1]);
  }
  if (gaps.empty()) return 0.0;
  const double step = *std::min_element(gaps.begin(), gaps.end());
  for (double g : gaps)
    if (std::abs(g / step - std::round(g / step)) > 0.02) return 0.0;
  return step;
}

}  // namespace

Calibration calibrate_camera_response(std::span<const BracketSet> sets,
                                      const CalibrateOptions& o) {
  Calibration cal;
  std::mt19937_64 rng(o.seed);
  std::array<ResponseSamples, 3> samples;
  const int lo = code_of(static_cast<float>(o.low)), hi = code_of(static_cast<float>(o.high));
  for (auto& s : samples) {
    s.low = lo;
    s.high = hi;
  }
  int ch = 1;
  bool any = false;
  for (const BracketSet& s : sets) {
    if (s.images.size() < 2) continue;
    any = true;
    ch = std::max(ch, s.images[0]->channels >= 3 ? 3 : 1);
    sample_set(s, o, rng, samples, cal);
  }
  if (!any) fail("response: calibrating needs a set of at least 2 brackets, found none");
  if (cal.points < 2)
    fail("response: no pixel is valid, flat and static in every bracket; cannot calibrate");
  for (int c = 0; c < 3; ++c) {
    std::set<int> seen;
    for (std::uint8_t z : samples[static_cast<std::size_t>(c)].code)
      if (samples[static_cast<std::size_t>(c)].weight(z) > 0.0) seen.insert(z);
    cal.codes_covered[static_cast<std::size_t>(c)] = static_cast<int>(seen.size());
  }
  cal.scores.push_back({"debevec_malik", 0, held_out("debevec_malik", 0, samples, ch, o)});
  cal.scores.push_back({"robertson", 0, held_out("robertson", 0, samples, ch, o)});
  SolverScore mn{"mitsunaga_nayar", 0, 1e300};
  for (int d = 3; d <= 7; ++d) {
    const double e = held_out("mitsunaga_nayar", d, samples, ch, o);
    if (e < mn.held_out) mn = {"mitsunaga_nayar", d, e};
  }
  cal.scores.push_back(mn);
  // Exposures on a lattice of equal steps leave a curve periodic in the step free: only
  // Debevec-Malik's smoothness term settles it, so auto takes it there.
  const double step = lattice_step_stops(sets);
  const std::string wanted = o.solver != "auto" ? o.solver : step > 0.0 ? "debevec_malik" : "";
  const SolverScore* pick = nullptr;
  std::string scores;
  for (const SolverScore& s : cal.scores) {
    scores += fmt::format("{}{}{} {:.4f}", scores.empty() ? "" : ", ", s.solver,
                          s.degree ? fmt::format(" (degree {})", s.degree) : "", s.held_out);
    if (wanted.empty() ? (pick == nullptr || s.held_out < pick->held_out) : s.solver == wanted)
      pick = &s;
  }
  if (pick == nullptr) fail("response: unknown solver '{}'", o.solver);
  cal.solver = pick->solver;
  cal.degree = pick->degree;
  const std::string why =
      o.solver != "auto" ? "named by camera.solver: as asked"
      : step > 0.0
          ? fmt::format(
                "chosen by the exposures: they are {:.3g}-stop steps, which leave a curve "
                "periodic in that step free of the data (no residual can see it), so the "
                "smooth solver",
                step)
          : std::string("chosen by the data: the lowest residual");
  cal.reason = fmt::format("{}; held-out RMS residual in stops over {} points: {}", why,
                           cal.points, scores);
  cal.response.curve = ResponseCurve::table;
  for (int c = 0; c < 3; ++c)
    cal.response.log_table[static_cast<std::size_t>(c)] =
        c < ch ? solve(pick->solver, pick->degree, samples[static_cast<std::size_t>(c)], o)
               : cal.response.log_table[0];
  return cal;
}

}  // namespace relight::math
