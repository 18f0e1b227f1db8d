#pragma once
/// Optimisation of the projection of an env map on the lighting basis (thesis 2.5 and 5.7):
/// box-constrained min ||A x - y||^2 in original space (eq. 5.11-5.12) or in principal
/// component space, min ||E^T (A x - y)||^2 (eq. 2.9, E the principal directions of A's
/// columns). Both reduce to a quadratic x^T G x - 2 h^T x + c on N variables (N = lighting
/// conditions), solved exactly by Lawson-Hanson NNLS (lower bound 0) or by NLopt (LD_LBFGS or
/// LD_MMA with the analytic gradient, any box) on variables rescaled to order one.
///
/// Two designs of A are offered:
///  - `masks` with objective `irradiance` (the default) or `radiance`: the variables scale the
///    incoming (mask-integrated) weights, x = 1 being no optimisation, and the fit is on what the
///    relit image depends on: the light the weighted conditions really gave, the reconstruction
///    R_c = sum_k x_k w_kc P_kc of condition k's processed probe P_k, against the env map L.
///    `irradiance` compares the irradiance R and L give a diffuse surface at every normal (the
///    cosine-convolved spherical harmonics of bands 0-2, which hold > 99% of it: Ramamoorthi and
///    Hanrahan 2001): "model only what the scene requires". `radiance` compares R and L pixel
///    by pixel on the sphere (L2, solid-angle weighted). Started from x = 1, and never ending
///    above the objective there;
///  - `masks` with objective `thesis` (eq. 5.12 as the thesis wrote it): column k is alpha_k (the
///  mean-channel weight of mask k
///    after integration) on the pixels of mask k, y = I sin(theta) (intensity x solid angle),
///    and the optimised weight of condition k is x_k |M_k| times its incoming RGB weight
///    (rescale mask_size, the default: x_k alpha_k approximates the map per pixel, so x_k |M_k|
///    is the share of mask k's energy kept, 1 for disjoint masks; the incoming weight may be in
///    any units, e.g. lighting_basis units probe) or x_k times it (rescale none: the thesis's
///    literal weights, of order 1/|M_k|);
///  - `probes`: column k is condition k's own lat-long probe, y the env map, both times
///    sqrt(solid angle) so the norm is the L2 norm on the sphere; solved per colour channel,
///    the optimised weight of condition k in channel c is x_kc. This is the projection of the
///    env map on the lighting the conditions really had (exact relighting when the env map is
///    a non-negative combination of the probes).
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "math/image.h"
#include "stages/stage.h"

namespace relight::stages {

/// f(x) = x^T G x - 2 h^T x + c  (= ||A x - y||^2 with G = A^T A, h = A^T y, c = y^T y).
struct QuadraticProblem {
  int n = 0;
  std::vector<double> g;  ///< n x n row-major, symmetric positive semi-definite
  std::vector<double> h;  ///< n
  double c = 0.0;         ///< constant term (0 when unknown, e.g. in PCA space)

  /// f(x).
  double value(const std::vector<double>& x) const;
};

/// The space the problem is solved in.
enum class OptimiseSpace { original, pca };
/// The solver.
enum class OptimiseSolver { nnls, lbfgs, mma };

/// What the `masks` basis fits (see the top of this file).
enum class MaskObjective { irradiance, radiance, thesis };
/// Where objective irradiance compares the irradiance: at the normals the camera sees (n.z > 0,
/// weighted by n.z, the projected area: the image of a diffuse sphere), or over every normal.
enum class IrradianceNormals { visible, sphere };

/// Options; defaults give the exact NNLS solution in original space.
struct OptimiseOptions {
  OptimiseSpace space = OptimiseSpace::original;
  OptimiseSolver solver = OptimiseSolver::nnls;
  double upper = std::numeric_limits<double>::infinity();  ///< upper bound on every x_k
  /// Tikhonov term ridge * mean(diag G) * ||x||^2: makes a rank-deficient basis (two identical
  /// conditions) well posed, the twins sharing the weight evenly.
  double ridge = 1e-9;
  int components = 0;          ///< PCA components kept (<= 0: all that are non-degenerate)
  int max_evaluations = 5000;  ///< NLopt budget
  double tolerance = 1e-12;    ///< NLopt relative tolerance on f
  /// Starting point (empty: the per-variable 1-D optima). When given, NLopt starts there and
  /// the result is never worse than it: if the solver ends above f(start), start is returned.
  std::vector<double> start;
};

/// The result of one solve.
struct OptimiseResult {
  std::vector<double> x;   ///< minimiser, in [0, upper]; finite
  double objective = 0.0;  ///< f(x) of the problem as given (original or PCA space)
  int evaluations = 0;     ///< NNLS outer iterations or NLopt evaluations
  std::string status;      ///< "ok", or what the solver reported
};

/// Builds the normal equations from a row-major P x N design matrix and P targets.
QuadraticProblem least_squares_problem(const std::vector<double>& a, const std::vector<double>& y,
                                       int p, int n);

/// The problem in `space` (original: unchanged; pca: eq. 2.9 via math::pca_normal_equations).
QuadraticProblem problem_in_space(const QuadraticProblem& q, OptimiseSpace space, int components);

/// Minimises q over [0, upper]^n with the chosen solver (with the ridge added). Throws
/// UserError when `upper` is finite and the solver is nnls (Lawson-Hanson handles only the
/// lower bound) or upper <= 0. Never returns NaN: non-finite solver output falls back to the
/// NNLS solution and says so in `status`. An all-zero problem (black env map) gives x = 0.
OptimiseResult solve_box_least_squares(const QuadraticProblem& q, const OptimiseOptions& options);

/// The thesis's eq. 5.12 problem for one rotation: masks (N x W x H membership, as
/// lighting_basis writes masks.rla), the N x 3 integrated weights of that rotation, and the
/// rotated env map (RGB, W x H).
QuadraticProblem mask_problem(const std::vector<float>& masks, int n, const Image& envmap,
                              const std::vector<double>& weights_rgb);

/// Features of an RGB lat-long map that the `masks` objectives compare, channel-major
/// ([c * m + j], 3m values). irradiance: from the 9 cosine-convolved real spherical-harmonic
/// coefficients A_l L_lm per channel, either (normals visible) the irradiance E(n) at the
/// normals of a 32 x 16 grid with n.z > 0 times sqrt(n.z dOmega), or (normals sphere) the 9
/// coefficients themselves (their L2 norm is that of the irradiance over all normals);
/// radiance: every pixel times sqrt(solid angle). `thesis` is refused.
std::vector<double> light_features(const Image& map, MaskObjective objective,
                                   IrradianceNormals normals = IrradianceNormals::visible);

/// The reconstruction problem: min_x || sum_k x_k w_kc F_k,c - F_L,c ||^2 over every channel c
/// and feature, with F_k the features of condition k's probe (`probe_features`, each 3m) and
/// F_L those of the env map (3m), w the N x 3 incoming weights of the rotation.
QuadraticProblem reconstruction_problem(const std::vector<std::vector<double>>& probe_features,
                                        const std::vector<double>& env_features,
                                        const std::vector<double>& weights_rgb);

/// The `probes` problem of channel c for one rotation: each probe (RGB lat-long, the env map's
/// size) is a column; rows are pixels times sqrt(solid angle).
QuadraticProblem probe_problem(const std::vector<Image>& probes, const Image& envmap, int channel);

/// Stage `optimise`. Inputs: "envmap" (working-resolution map), "weights" (weights.rla and
/// weights.json of lighting_basis or integrate), and "masks" (masks.rla; basis masks) or
/// "probes" (one lat-long probe per condition; basis probes, and basis masks unless objective
/// thesis). Params: basis (masks | probes, default masks), objective (masks basis: irradiance,
/// default; radiance; thesis = eq. 5.12), normals (objective irradiance: visible, default, or
/// sphere), rescale (mask_size | none, objective thesis), space
/// (original | pca), solver (nnls | lbfgs | mma), upper (bound, default none), ridge (1e-9),
/// components (0), max_evaluations (NLopt, 5000). Outputs: weights.rla, weights.json (optimised,
/// same shape and angles) and optimise.json (per rotation: x, objective, objective_at_start (x = 1;
/// masks objectives irradiance and radiance), evaluations, status).
void run_optimise(const StageIO& io);

}  // namespace relight::stages
