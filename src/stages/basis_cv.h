#pragma once
/// Cross-validation of the lighting models on a capture (the `basis` stage's choice): each
/// candidate predicts the images of held-out lights from the other lights, on a sample of
/// pixels, and is scored like `evaluate`'s leave-one-light-out: per held-out light the
/// relative RMSE sqrt(sum (pred - true)^2 / sum true^2) over the sampled pixels and channels,
/// averaged over the lights. Leave-one-light-out for N <= 64 lights, else k-fold (light i in
/// fold (i * 7919) mod N mod k, a fixed shuffle). Candidates:
///  - voronoi: the nearest training light's image (what Voronoi relighting gives for a
///    light between samples; evaluate's "nearest");
///  - lambertian, ptm, hsh1..3, rbf: fitted on the training lights (rbf: centred on them,
///    with the width of the whole light set), evaluated at the held-out direction, clamped
///    at 0 (no negative light).
/// A candidate the training lights cannot determine (too few or degenerate directions in
/// some fold) is skipped with the reason, never scored with NaN.
///
/// Near lights (math/near_light.h): every sampled pixel has its own light directions and
/// inverse-square gains (PixelLights). Each pixel is then scored as the fit stages model it:
/// its samples divided by the gains, the candidate fitted or the nearest light found in its
/// own directions (rbf centred on the training lights' reference directions), the prediction
/// multiplied by the held-out light's gain there. A pixel whose own directions do not
/// determine a basis in a fold uses the reference directions' fit, as fit_linear_basis_near.
#include <string>
#include <vector>

#include "artifacts/directions.h"
#include "math/lambertian.h"
#include "math/light_basis.h"

namespace relight::stages {

/// A candidate model: voronoi, or a basis (its centres/width for rbf are taken from the
/// training lights and `rbf_sigma` at run time).
struct Candidate {
  std::string name;  ///< voronoi, lambertian, ptm, hsh1, hsh2, hsh3, rbf
  bool voronoi = false;
  math::LightBasis basis;
};

/// Options of the cross-validation.
struct CvOptions {
  double lambda = 1e-3;
  math::LambertianFitOptions lambertian;
  double rbf_sigma = 0.0;  ///< radians; 0: math::rbf_default_sigma of all lights
  int folds = 8;           ///< for N > 64
};

/// Near lights: every sampled pixel's light directions (unit, toward the light) and gains,
/// directions[q * N + i] and gains[q * N + i] for pixel q, light i (math::near_samples_at_pixel).
struct PixelLights {
  std::vector<math::Vec3> directions;
  std::vector<double> gains;
};

/// The outcome of one candidate.
struct CvScore {
  std::string name;
  bool ok = false;
  std::string skipped;  ///< why, when !ok
  double error = 0.0;   ///< mean relative RMSE over the lights
};

/// The candidate list for `auto`: voronoi, lambertian, ptm, hsh1, hsh2, hsh3, rbf.
std::vector<Candidate> all_candidates();

/// The number of folds for `n` lights: n for n <= 64 (leave one light out), else
/// min(options.folds, n).
int fold_count(int n, const CvOptions& options);

/// Scores `candidate` on `samples` (pixels x N x 3, intensities divided out, as
/// gather_samples) under `lights`; with `near` (near lights) each pixel with its own
/// directions and gains (file comment).
CvScore cross_validate(const Candidate& candidate, const artifacts::LightSet& lights,
                       const std::vector<float>& samples, const CvOptions& options,
                       const PixelLights* near = nullptr);

}  // namespace relight::stages
