#include "stages/optimise.h"

#include <fmt/format.h>
#include <nlopt.h>

#include <algorithm>
#include <cmath>

#include "artifacts/masks.h"
#include "artifacts/weights.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "math/nnls.h"
#include "math/pca.h"
#include "stages/lighting_basis_masks.h"
#include "stages/params.h"

namespace relight::stages {

using artifacts::MaskBasis;
using artifacts::read_masks;
using artifacts::read_weights;
using artifacts::Weights;
using artifacts::write_weights;

double QuadraticProblem::value(const std::vector<double>& x) const {
  const auto un = static_cast<std::size_t>(n);
  double f = c;
  for (std::size_t i = 0; i < un; ++i) {
    double gx = 0.0;
    for (std::size_t k = 0; k < un; ++k) gx += g[i * un + k] * x[k];
    f += x[i] * gx - 2.0 * h[i] * x[i];
  }
  return f;
}

QuadraticProblem least_squares_problem(const std::vector<double>& a, const std::vector<double>& y,
                                       int p, int n) {
  QuadraticProblem q;
  q.n = n;
  math::normal_equations(a, y, p, n, q.g, q.h);
  for (double v : y) q.c += v * v;
  return q;
}

QuadraticProblem problem_in_space(const QuadraticProblem& q, OptimiseSpace space, int components) {
  if (space == OptimiseSpace::original) return q;
  const math::PcaNormalEquations pca = math::pca_normal_equations(q.g, q.h, q.n, components);
  QuadraticProblem out;
  out.n = q.n;
  out.g = pca.g;
  out.h = pca.h;
  return out;
}

namespace {

struct Scaled {
  const std::vector<double>* g;
  const std::vector<double>* h;
  std::vector<double> s;
  double f_scale = 1.0;
  int evaluations = 0;
};

double scaled_objective(unsigned n, const double* u, double* grad, void* data) {
  auto* sc = static_cast<Scaled*>(data);
  ++sc->evaluations;
  const auto& g = *sc->g;
  const auto& h = *sc->h;
  std::vector<double> x(n);
  for (unsigned i = 0; i < n; ++i) x[i] = sc->s[i] * u[i];
  double f = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    double gx = 0.0;
    for (unsigned k = 0; k < n; ++k) gx += g[static_cast<std::size_t>(i) * n + k] * x[k];
    f += x[i] * gx - 2.0 * h[i] * x[i];
    if (grad) grad[i] = 2.0 * sc->s[i] * (gx - h[i]) / sc->f_scale;
  }
  return f / sc->f_scale;
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

/// The optimiser's answer unless the start is strictly better on q (a solver stopped early,
/// the ridge, roundoff): optimisation never ends worse than where it began.
OptimiseResult keep_start_if_better(const QuadraticProblem& q, OptimiseResult r,
                                    const std::vector<double>& start) {
  if (start.empty()) return r;
  const double f0 = q.value(start);
  if (f0 < r.objective) {
    r.x = start;
    r.objective = f0;
    r.status +=
        r.status == "ok" ? "; kept the start (the solver ended above it)" : "; kept the start";
  }
  return r;
}

}  // namespace

OptimiseResult solve_box_least_squares(const QuadraticProblem& q, const OptimiseOptions& options) {
  if (!(options.upper > 0.0)) fail("optimise: 'upper' must be > 0, found {}", options.upper);
  if (options.solver == OptimiseSolver::nnls && std::isfinite(options.upper))
    fail(
        "optimise: solver 'nnls' handles only the lower bound 0; an upper bound ({}) needs "
        "solver 'lbfgs' or 'mma'",
        options.upper);
  const auto un = static_cast<std::size_t>(q.n);
  if (!all_finite(q.g) || !all_finite(q.h))
    fail("optimise: the problem holds non-finite values (is the env map or a probe NaN/Inf?)");
  std::vector<double> g = q.g;
  double mean_diag = 0.0;
  for (std::size_t i = 0; i < un; ++i) mean_diag += g[i * un + i] / static_cast<double>(un);
  for (std::size_t i = 0; i < un; ++i) g[i * un + i] += options.ridge * mean_diag;
  OptimiseResult r;
  r.status = "ok";
  const math::NnlsResult exact = math::nnls_normal(g, q.h, q.n);
  // The start, inside the box (empty when none is given).
  std::vector<double> start = options.start;
  if (!start.empty() && start.size() != un)
    fail("optimise: the start has {} values; the problem has {} variables", start.size(), un);
  if (!all_finite(start)) fail("optimise: the start holds non-finite values");
  for (double& v : start) v = std::clamp(v, 0.0, options.upper);
  if (options.solver == OptimiseSolver::nnls) {
    r.x = exact.x;
    r.evaluations = exact.iterations;
    if (!exact.converged) r.status = "nnls reached its iteration limit";
    r.objective = q.value(r.x);
    return keep_start_if_better(q, std::move(r), start);
  }
  double hmax = 0.0;
  for (double v : q.h) hmax = std::max(hmax, std::abs(v));
  r.x.assign(un, 0.0);
  if (!(hmax > 0.0)) {  // y orthogonal to every column (e.g. a black env map): x = 0
    r.objective = q.value(r.x);
    return keep_start_if_better(q, std::move(r), start);
  }
  Scaled sc{&g, &q.h, std::vector<double>(un, 1.0), 0.0, 0};
  std::vector<double> lower(un, 0.0), upper(un), u(un);
  const bool started = start.size() == un;
  for (std::size_t k = 0; k < un; ++k) {
    const double gkk = g[k * un + k];
    sc.s[k] = gkk > 0.0 ? std::max(q.h[k], 1e-3 * hmax) / gkk : 1.0;
    if (started && start[k] > 0.0) sc.s[k] = start[k];  // the start is order one by definition
    sc.f_scale += gkk > 0.0 ? sc.s[k] * std::max(q.h[k], 1e-3 * hmax) : 0.0;
    upper[k] = gkk > 0.0 ? options.upper / sc.s[k] : 0.0;  // an empty column stays at 0
    u[k] = std::min(started ? start[k] / sc.s[k] : 1.0, upper[k]);
  }
  if (!(sc.f_scale > 0.0)) sc.f_scale = 1.0;
  nlopt_opt opt =
      nlopt_create(options.solver == OptimiseSolver::lbfgs ? NLOPT_LD_LBFGS : NLOPT_LD_MMA,
                   static_cast<unsigned>(q.n));
  nlopt_set_lower_bounds(opt, lower.data());
  nlopt_set_upper_bounds(opt, upper.data());
  nlopt_set_min_objective(opt, scaled_objective, &sc);
  nlopt_set_ftol_rel(opt, options.tolerance);
  nlopt_set_xtol_rel(opt, 1e-10);
  nlopt_set_maxeval(opt, options.max_evaluations);
  double fmin = 0.0;
  const nlopt_result res = nlopt_optimize(opt, u.data(), &fmin);
  nlopt_destroy(opt);
  for (std::size_t k = 0; k < un; ++k) r.x[k] = std::clamp(sc.s[k] * u[k], 0.0, options.upper);
  r.evaluations = sc.evaluations;
  if (res < 0 || !all_finite(r.x)) {
    // NLopt gave up (roundoff, bad input): the exact solution is the safe answer when it fits
    // the box, and its clamp otherwise.
    r.status =
        fmt::format("nlopt returned {}; used the clamped NNLS solution", static_cast<int>(res));
    for (std::size_t k = 0; k < un; ++k) r.x[k] = std::clamp(exact.x[k], 0.0, options.upper);
  } else if (res == NLOPT_MAXEVAL_REACHED) {
    r.status = "nlopt reached max_evaluations";
  }
  r.objective = q.value(r.x);
  return keep_start_if_better(q, std::move(r), start);
}

namespace {

/// The nine real spherical harmonics of bands 0-2 at unit direction d.
void sh9(const math::Vec3& d, double* y) {
  y[0] = 0.282094791773878;
  y[1] = 0.488602511902920 * d.y;
  y[2] = 0.488602511902920 * d.z;
  y[3] = 0.488602511902920 * d.x;
  y[4] = 1.092548430592079 * d.x * d.y;
  y[5] = 1.092548430592079 * d.y * d.z;
  y[6] = 0.315391565252520 * (3.0 * d.z * d.z - 1.0);
  y[7] = 1.092548430592079 * d.x * d.z;
  y[8] = 0.546274215296040 * (d.x * d.x - d.y * d.y);
}

}  // namespace

QuadraticProblem mask_problem(const std::vector<float>& masks, int n, const Image& envmap,
                              const std::vector<double>& weights_rgb) {
  const int w = envmap.width, h = envmap.height;
  const std::size_t px = static_cast<std::size_t>(w) * h;
  if (masks.size() != px * static_cast<std::size_t>(n))
    fail("optimise: masks.rla holds {} values; expected {} masks of {}x{}", masks.size(), n, w, h);
  const auto solid = math::latlong_row_solid_angles(w, h);
  QuadraticProblem q;
  q.n = n;
  q.g.assign(static_cast<std::size_t>(n) * n, 0.0);
  q.h.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<double> alpha(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < alpha.size(); ++k)
    alpha[k] = (weights_rgb[k * 3] + weights_rgb[k * 3 + 1] + weights_rgb[k * 3 + 2]) / 3.0;
  std::vector<std::size_t> members;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const std::size_t p = static_cast<std::size_t>(j) * w + i;
      const float* v = envmap.pixel(i, j);
      const double intensity =
          envmap.channels >= 3 ? (v[0] + v[1] + v[2]) / 3.0 : static_cast<double>(v[0]);
      const double y = intensity * solid[static_cast<std::size_t>(j)];
      members.clear();
      for (std::size_t k = 0; k < alpha.size(); ++k)
        if (masks[k * px + p] > 0.5f) members.push_back(k);
      if (members.empty()) continue;  // eq. 5.12 sums over mask pixels only
      q.c += y * y;
      for (std::size_t a : members) {
        q.h[a] += alpha[a] * y;
        for (std::size_t b : members)
          q.g[a * static_cast<std::size_t>(n) + b] += alpha[a] * alpha[b];
      }
    }
  return q;
}

std::vector<double> light_features(const Image& map, MaskObjective objective,
                                   IrradianceNormals normals) {
  if (objective == MaskObjective::thesis)
    fail("optimise: objective 'thesis' (eq. 5.12) has no light features");
  const int w = map.width, h = map.height;
  const auto solid = math::latlong_row_solid_angles(w, h);
  auto value = [&map](int i, int j, int c) {
    return static_cast<double>(map.at(i, j, map.channels >= 3 ? c : 0));
  };
  std::vector<double> f;
  if (objective == MaskObjective::radiance) {
    const std::size_t m = static_cast<std::size_t>(w) * h;
    f.assign(3 * m, 0.0);
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j < h; ++j) {
        const double s = std::sqrt(solid[static_cast<std::size_t>(j)]);
        for (int i = 0; i < w; ++i)
          f[static_cast<std::size_t>(c) * m + static_cast<std::size_t>(j) * w + i] =
              s * value(i, j, c);
      }
    return f;
  }
  // Irradiance coefficients of a diffuse surface: the real spherical harmonics of bands 0-2 of
  // the map times the cosine lobe's band factors A_l (pi, 2pi/3, pi/4; Ramamoorthi and
  // Hanrahan 2001).
  constexpr double band[9] = {
      math::kPi,       2.0 * math::kPi / 3.0, 2.0 * math::kPi / 3.0, 2.0 * math::kPi / 3.0,
      math::kPi / 4.0, math::kPi / 4.0,       math::kPi / 4.0,       math::kPi / 4.0,
      math::kPi / 4.0};
  double e[27] = {};
  double y[9];
  for (int j = 0; j < h; ++j) {
    const double om = solid[static_cast<std::size_t>(j)];
    for (int i = 0; i < w; ++i) {
      sh9(math::latlong_pixel_direction(i, j, w, h), y);
      for (int c = 0; c < 3; ++c) {
        const double v = value(i, j, c) * om;
        if (v == 0.0) continue;
        for (int b = 0; b < 9; ++b) e[c * 9 + b] += band[b] * y[b] * v;
      }
    }
  }
  if (normals == IrradianceNormals::sphere) return std::vector<double>(e, e + 27);
  // The irradiance at the normals the camera sees (DESIGN: it is at +z, visible surfaces face
  // +z), each weighted by its projected area n.z: sqrt(n.z dOmega) E(n) on a 32 x 16 grid of
  // normals, so the squared norm is the image error of a diffuse sphere of unit albedo.
  constexpr int gw = 32, gh = 16;
  const auto gsolid = math::latlong_row_solid_angles(gw, gh);
  std::vector<double> out[3];
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) {
      const math::Vec3 n = math::latlong_pixel_direction(i, j, gw, gh);
      if (!(n.z > 0.0)) continue;
      const double s = std::sqrt(n.z * gsolid[static_cast<std::size_t>(j)]);
      sh9(n, y);
      for (int c = 0; c < 3; ++c) {
        double v = 0.0;
        for (int b = 0; b < 9; ++b) v += e[c * 9 + b] * y[b];
        out[c].push_back(s * v);
      }
    }
  f = out[0];
  f.insert(f.end(), out[1].begin(), out[1].end());
  f.insert(f.end(), out[2].begin(), out[2].end());
  return f;
}

QuadraticProblem reconstruction_problem(const std::vector<std::vector<double>>& probe_features,
                                        const std::vector<double>& env_features,
                                        const std::vector<double>& weights_rgb) {
  const std::size_t n = probe_features.size(), size = env_features.size(), m = size / 3;
  if (size % 3 != 0 || weights_rgb.size() != 3 * n)
    fail("optimise: {} features and {} weights for {} conditions do not fit", size,
         weights_rgb.size(), n);
  for (const auto& f : probe_features)
    if (f.size() != size)
      fail("optimise: a probe has {} features; the env map has {}", f.size(), size);
  QuadraticProblem q;
  q.n = static_cast<int>(n);
  q.g.assign(n * n, 0.0);
  q.h.assign(n, 0.0);
  for (double v : env_features) q.c += v * v;
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < n; ++k) {
      const double wk = weights_rgb[k * 3 + c];
      if (wk == 0.0) continue;
      const double* fk = probe_features[k].data() + c * m;
      const double* fl = env_features.data() + c * m;
      double hk = 0.0;
      for (std::size_t j = 0; j < m; ++j) hk += fk[j] * fl[j];
      q.h[k] += wk * hk;
      for (std::size_t l = k; l < n; ++l) {
        const double wl = weights_rgb[l * 3 + c];
        if (wl == 0.0) continue;
        const double* fo = probe_features[l].data() + c * m;
        double gkl = 0.0;
        for (std::size_t j = 0; j < m; ++j) gkl += fk[j] * fo[j];
        q.g[k * n + l] += wk * wl * gkl;
        if (l != k) q.g[l * n + k] += wk * wl * gkl;
      }
    }
  return q;
}

QuadraticProblem probe_problem(const std::vector<Image>& probes, const Image& envmap, int channel) {
  const int w = envmap.width, h = envmap.height, n = static_cast<int>(probes.size());
  const auto solid = math::latlong_row_solid_angles(w, h);
  QuadraticProblem q;
  q.n = n;
  q.g.assign(static_cast<std::size_t>(n) * n, 0.0);
  q.h.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<double> a(static_cast<std::size_t>(n));
  auto value = [channel](const Image& im, int i, int j) {
    return static_cast<double>(im.at(i, j, im.channels >= 3 ? channel : 0));
  };
  for (int j = 0; j < h; ++j) {
    const double om = solid[static_cast<std::size_t>(j)];
    for (int i = 0; i < w; ++i) {
      for (std::size_t k = 0; k < a.size(); ++k) a[k] = value(probes[k], i, j);
      const double y = value(envmap, i, j);
      q.c += om * y * y;
      for (std::size_t k = 0; k < a.size(); ++k) {
        if (a[k] == 0.0) continue;
        q.h[k] += om * a[k] * y;
        for (std::size_t l = 0; l < a.size(); ++l) q.g[k * a.size() + l] += om * a[k] * a[l];
      }
    }
  }
  return q;
}

namespace {
constexpr SlotDecl kOptimiseInputs[] = {
    {"envmap", Arity::one, ArtifactType::envmap}, {"weights", Arity::one, ArtifactType::weights},
    {"angles", Arity::one, ArtifactType::angles}, {"masks", Arity::optional, ArtifactType::masks},
    {"probes", Arity::any, ArtifactType::envmap},
};
constexpr OutputDecl kOptimiseOutputs[] = {
    {"weights", "weights.rla", ArtifactType::weights},
    {"angles", "weights.json", ArtifactType::angles},
    {"report", "optimise.json", ArtifactType::table},
};
constexpr ParamDecl kOptimiseParams[] = {
    {.name = "basis",
     .type = ParamType::choice,
     .default_json = R"("masks")",
     .choices = "masks|probes",
     .user = true,
     .doc = "Design matrix: masks (eq. 5.12) or probes."},
    {.name = "space",
     .type = ParamType::choice,
     .default_json = R"("original")",
     .choices = "original|pca",
     .user = true,
     .doc = "original (eq. 5.12) or pca (eq. 2.9)."},
    {.name = "solver",
     .type = ParamType::choice,
     .default_json = R"("nnls")",
     .choices = "nnls|nlopt|lbfgs|mma",
     .user = true,
     .doc = "nnls (exact Lawson-Hanson), nlopt (= lbfgs), lbfgs (NLopt LD_LBFGS) or mma (NLopt "
            "LD_MMA)."},
    {.name = "lower",
     .type = ParamType::number,
     .default_json = R"(0)",
     .lo = -1000000.0,
     .hi = 1000000.0,
     .user = true,
     .doc = "Lower bound of every variable: only 0 is supported (the planner refuses others).",
     .planner = true},
    {.name = "upper",
     .type = ParamType::number,
     .lo = 0.0,
     .hi = 1000000.0,
     .lo_open = true,
     .user = true,
     .doc = "Upper bound of every variable (none by default)."},
    {.name = "ridge",
     .type = ParamType::number,
     .default_json = R"(1e-9)",
     .lo = 0.0,
     .hi = 1.0,
     .user = true,
     .doc = "Tikhonov regularisation relative to the mean diagonal of A^T A."},
    {.name = "components",
     .type = ParamType::integer,
     .default_json = R"(0)",
     .lo = 0,
     .hi = 100000,
     .user = true,
     .doc = "Principal components kept (space pca)."},
    {.name = "max_iterations",
     .type = ParamType::integer,
     .default_json = R"(5000)",
     .lo = 1,
     .hi = 100000000,
     .user = true,
     .doc = "Solver iteration limit."},
    {.name = "objective",
     .type = ParamType::choice,
     .default_json = R"("irradiance")",
     .choices = "irradiance|radiance|thesis",
     .user = true,
     .doc = "What the optimised weights fit."},
    {.name = "normals",
     .type = ParamType::choice,
     .default_json = R"("visible")",
     .choices = "visible|sphere",
     .user = true,
     .doc = "Normals of the irradiance objective: visible (the camera's side, each weighted by "
            "its projected area; the default, closest to a Cycles render of the office room) or "
            "sphere (every normal alike)."},
    {.name = "rescale",
     .type = ParamType::choice,
     .default_json = R"("mask_size")",
     .choices = "mask_size|none",
     .user = true,
     .doc = "Mask weight rescaling of the thesis objective."},
};
}  // namespace

// Version 5: the default normals became visible (a default is not in a node's params, so
// the version keeps results cached under the old default from being reused).
RELIGHT_STAGE_KIND(optimise) = {"optimise",      5,           kOptimiseInputs, kOptimiseOutputs,
                                kOptimiseParams, run_optimise};

void run_optimise(const StageIO& io) {
  ParamReader p(relight_stage_kind_optimise, io.params);
  const std::string basis = p.choice("basis");
  OptimiseOptions options;
  options.space = p.choice("space") == "pca" ? OptimiseSpace::pca : OptimiseSpace::original;
  const std::string solver = p.choice("solver");  // nlopt is lbfgs
  options.solver = solver == "nnls"  ? OptimiseSolver::nnls
                   : solver == "mma" ? OptimiseSolver::mma
                                     : OptimiseSolver::lbfgs;
  if (p.has("upper")) options.upper = p.number("upper");
  options.ridge = p.number("ridge");
  options.components = p.integer("components");
  options.max_evaluations = p.integer("max_iterations");
  const std::string objective_name = p.choice("objective");
  const IrradianceNormals normals =
      p.choice("normals") == "visible" ? IrradianceNormals::visible : IrradianceNormals::sphere;
  const MaskObjective objective = objective_name == "irradiance" ? MaskObjective::irradiance
                                  : objective_name == "radiance" ? MaskObjective::radiance
                                                                 : MaskObjective::thesis;
  const bool rescale_by_size = p.choice("rescale") == "mask_size";
  p.finish();
  const Weights in = read_weights(io.input("weights"), io.input("angles"));
  const Image envmap = io::read_image(io.input("envmap"));
  const int n = in.lights;
  std::vector<float> masks;
  std::vector<Image> probes;
  MaskBasis mask_basis;
  std::vector<double> mask_pixels;
  if (basis == "masks") {
    mask_basis = read_masks(io.input("masks"));
    if (mask_basis.count != n || mask_basis.height != envmap.height ||
        mask_basis.width != envmap.width)
      fail("optimise: {} must be a [{}, {}, {}] mask array", io.input("masks").string(), n,
           envmap.height, envmap.width);
    masks.assign(mask_basis.member.begin(), mask_basis.member.end());
    for (int k = 0; k < n; ++k) mask_pixels.push_back(static_cast<double>(mask_basis.pixels(k)));
  }
  const bool reconstruct = basis == "masks" && objective != MaskObjective::thesis;
  if (basis == "probes" || reconstruct) {
    for (const auto& f : io.input_list("probes")) {
      Image pr = io::read_image(f);
      if (!pr.same_size(envmap)) pr = math::resample_latlong(pr, envmap.width, envmap.height);
      probes.push_back(std::move(pr));
    }
    if (probes.size() != static_cast<std::size_t>(n))
      fail("optimise: {} needs one probe per condition ({}), found {}",
           basis == "probes" ? "basis 'probes'" : "objective '" + objective_name + "'", n,
           probes.size());
  }
  // The probes' features are the same for every rotation (only the env map turns).
  std::vector<std::vector<double>> probe_features;
  if (reconstruct)
    for (const Image& pr : probes) probe_features.push_back(light_features(pr, objective, normals));
  Weights out = in;
  nlohmann::json report = nlohmann::json::array();
  for (int r = 0; r < in.rotations; ++r) {
    const double angle = in.angles_deg[static_cast<std::size_t>(r)];
    const Image rotated =
        angle == 0.0 ? envmap : math::rotate_latlong_y(envmap, angle * math::kPi / 180.0);
    nlohmann::json entry = {{"angle_deg", angle}};
    if (reconstruct) {
      std::vector<double> wk(in.w.begin() + static_cast<std::ptrdiff_t>(r) * n * 3,
                             in.w.begin() + static_cast<std::ptrdiff_t>(r + 1) * n * 3);
      for (double& v : wk)
        if (!std::isfinite(v))
          fail("optimise: the incoming weights of rotation {} hold a non-finite value", angle);
      // x = 1 is no optimisation: the solve starts there and never ends above it.
      const QuadraticProblem q = problem_in_space(
          reconstruction_problem(probe_features, light_features(rotated, objective, normals), wk),
          options.space, options.components);
      OptimiseOptions o = options;
      o.start.assign(static_cast<std::size_t>(n), 1.0);
      const OptimiseResult res = solve_box_least_squares(q, o);
      for (int k = 0; k < n; ++k)
        for (int c = 0; c < 3; ++c) {
          const auto i = static_cast<std::size_t>(k) * 3 + static_cast<std::size_t>(c);
          out.w[static_cast<std::size_t>(r) * n * 3 + i] =
              res.x[static_cast<std::size_t>(k)] * wk[i];
        }
      entry["factor"] = res.x;
      entry.update({{"objective_name", objective_name},
                    {"x", res.x},
                    {"objective", res.objective},
                    {"objective_at_start", q.value(o.start)},
                    {"evaluations", res.evaluations},
                    {"status", res.status}});
    } else if (basis == "masks") {
      std::vector<double> wk(in.w.begin() + static_cast<std::ptrdiff_t>(r) * n * 3,
                             in.w.begin() + static_cast<std::ptrdiff_t>(r + 1) * n * 3);
      // alpha_k of eq. 5.12 is the env map's own integral over mask k (eq. 5.9), whatever units
      // the incoming weights are in (lighting_basis units: probe divides them by the probes).
      const std::vector<double> alpha_rgb = integrate_masks(rotated, mask_basis);
      const QuadraticProblem q = problem_in_space(mask_problem(masks, n, rotated, alpha_rgb),
                                                  options.space, options.components);
      const OptimiseResult res = solve_box_least_squares(q, options);
      // x_k alpha_k approximates the map per pixel, so x_k |M_k| is the share of mask k's energy
      // the fit keeps: 1 for disjoint masks (nothing to correct), < 1 where masks overlap.
      std::vector<double> factor(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        factor[kk] = rescale_by_size ? res.x[kk] * mask_pixels[kk] : res.x[kk];
        if (!std::isfinite(factor[kk])) factor[kk] = 0.0;
      }
      for (int k = 0; k < n; ++k)
        for (int c = 0; c < 3; ++c)
          out.w[(static_cast<std::size_t>(r) * n + k) * 3 + c] =
              factor[static_cast<std::size_t>(k)] * wk[static_cast<std::size_t>(k) * 3 + c];
      entry["factor"] = factor;
      entry.update({{"objective_name", objective_name},
                    {"x", res.x},
                    {"objective", res.objective},
                    {"evaluations", res.evaluations},
                    {"status", res.status}});
    } else {
      for (int c = 0; c < 3; ++c) {
        const QuadraticProblem q =
            problem_in_space(probe_problem(probes, rotated, c), options.space, options.components);
        const OptimiseResult res = solve_box_least_squares(q, options);
        for (int k = 0; k < n; ++k)
          out.w[(static_cast<std::size_t>(r) * n + k) * 3 + c] = res.x[static_cast<std::size_t>(k)];
        entry["channels"].push_back({{"x", res.x},
                                     {"objective", res.objective},
                                     {"evaluations", res.evaluations},
                                     {"status", res.status}});
      }
    }
    report.push_back(entry);
    io.report(static_cast<double>(r + 1) / in.rotations, fmt::format("rotation {}", r));
  }
  write_weights(io.output_dir, out);
  write_file_atomic(io.output("optimise.json"), report.dump(2) + "\n");
}

}  // namespace relight::stages
