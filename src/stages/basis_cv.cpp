#include "stages/basis_cv.h"

#include <algorithm>
#include <cmath>

#include "math/rbf.h"
#include "math/ridge.h"

namespace relight::stages {

using artifacts::LightSet;

std::vector<Candidate> all_candidates() {
  std::vector<Candidate> out;
  Candidate v;
  v.name = "voronoi";
  v.voronoi = true;
  out.push_back(v);
  for (auto model : {math::BasisModel::lambertian, math::BasisModel::ptm}) {
    Candidate c;
    c.basis.model = model;
    c.name = c.basis.name();
    out.push_back(c);
  }
  for (int order = 1; order <= 3; ++order) {
    Candidate c;
    c.basis.model = math::BasisModel::hsh;
    c.basis.order = order;
    c.name = c.basis.name();
    out.push_back(c);
  }
  Candidate r;
  r.basis.model = math::BasisModel::rbf;
  r.name = "rbf";
  out.push_back(r);
  return out;
}

int fold_count(int n, const CvOptions& options) {
  return n <= 64 ? n : std::clamp(options.folds, 2, n);
}

namespace {

/// Per held-out light: prediction weights over the training lights (linear models), or
/// the index of the nearest training light (voronoi).
struct FoldModel {
  std::vector<int> train;
  std::vector<int> test;
};

std::vector<FoldModel> make_folds(int n, int k) {
  std::vector<FoldModel> folds(static_cast<std::size_t>(k));
  for (int i = 0; i < n; ++i) {
    const int f = static_cast<int>((static_cast<long long>(i) * 7919 % n) % k);
    folds[f].test.push_back(i);
  }
  for (auto& f : folds)
    for (int i = 0; i < n; ++i)
      if (std::find(f.test.begin(), f.test.end(), i) == f.test.end()) f.train.push_back(i);
  return folds;
}

}  // namespace

CvScore cross_validate(const Candidate& candidate, const LightSet& lights,
                       const std::vector<float>& samples, const CvOptions& options) {
  CvScore score;
  score.name = candidate.name;
  const int n = static_cast<int>(lights.directions.size());
  const std::size_t pixels = samples.size() / (static_cast<std::size_t>(n) * 3);
  if (n < 2) {
    score.skipped = "cross-validation needs at least 2 lights";
    return score;
  }
  const double sigma =
      options.rbf_sigma > 0 ? options.rbf_sigma : math::rbf_default_sigma(lights.directions);
  std::vector<double> se(static_cast<std::size_t>(n), 0.0), ref(static_cast<std::size_t>(n), 0.0);
  std::vector<float> train_y;
  std::vector<int> order;
  double coeffs[math::kLambertianTerms * 3];
  for (const FoldModel& fold : make_folds(n, fold_count(n, options))) {
    if (fold.test.empty()) continue;
    const int m = static_cast<int>(fold.train.size());
    std::vector<math::Vec3> dirs;
    for (int i : fold.train) dirs.push_back(lights.directions[i]);
    // Prediction rows r[t][s]: held-out light t from training light s (linear models).
    std::vector<double> rows;
    std::vector<int> nearest;
    const bool lambertian =
        !candidate.voronoi && candidate.basis.model == math::BasisModel::lambertian;
    if (candidate.voronoi) {
      for (int t : fold.test) {
        int best = 0;
        double best_dot = -2;
        for (int s = 0; s < m; ++s) {
          const double d = math::dot(dirs[s], lights.directions[t]);
          if (d > best_dot) {
            best_dot = d;
            best = s;
          }
        }
        nearest.push_back(best);
      }
    } else if (!lambertian) {
      math::LightBasis basis = candidate.basis;
      if (basis.model == math::BasisModel::rbf) {
        basis.centres = dirs;
        basis.sigma = sigma;
      }
      const int j = basis.terms();
      std::vector<double> a(static_cast<std::size_t>(m) * j), b(static_cast<std::size_t>(j));
      for (int s = 0; s < m; ++s) basis.eval(dirs[s], &a[static_cast<std::size_t>(s) * j]);
      std::string why;
      const std::vector<double> p = math::ridge_pseudo_inverse(a, m, j, options.lambda, &why);
      if (p.empty()) {
        score.skipped = why + " (with a light held out)";
        return score;
      }
      for (int t : fold.test) {
        basis.eval(lights.directions[t], b.data());
        for (int s = 0; s < m; ++s) {
          double v = 0;
          for (int q = 0; q < j; ++q) v += b[q] * p[static_cast<std::size_t>(q) * m + s];
          rows.push_back(v);
        }
      }
    } else if (m < math::kLambertianTerms) {
      score.skipped = "lambertian needs at least 4 lights with one held out";
      return score;
    }
    train_y.resize(static_cast<std::size_t>(m) * 3);
    for (std::size_t q = 0; q < pixels; ++q) {
      const float* y = samples.data() + q * n * 3;
      if (lambertian) {
        for (int s = 0; s < m; ++s)
          for (int c = 0; c < 3; ++c) train_y[s * 3 + c] = y[fold.train[s] * 3 + c];
        math::fit_lambertian_pixel(dirs, train_y.data(), options.lambertian, coeffs, order);
      }
      for (std::size_t ti = 0; ti < fold.test.size(); ++ti) {
        const int t = fold.test[ti];
        for (int c = 0; c < 3; ++c) {
          double pred = 0;
          if (candidate.voronoi) {
            pred = y[fold.train[nearest[ti]] * 3 + c];
          } else if (lambertian) {
            pred = math::lambertian_value(coeffs, c, lights.directions[t]);
          } else {
            const double* r = rows.data() + ti * m;
            for (int s = 0; s < m; ++s) pred += r[s] * y[fold.train[s] * 3 + c];
          }
          pred = std::max(0.0, pred);
          // Back in image units (the held-out light's intensity multiplied in).
          const double k = lights.intensities[t][c];
          const double truth = y[t * 3 + c] * k;
          se[t] += (pred * k - truth) * (pred * k - truth);
          ref[t] += truth * truth;
        }
      }
    }
  }
  double sum = 0;
  for (int t = 0; t < n; ++t) sum += ref[t] > 0 ? std::sqrt(se[t] / ref[t]) : std::sqrt(se[t]);
  score.error = sum / n;
  score.ok = std::isfinite(score.error);
  if (!score.ok) score.skipped = "the error is not finite";
  return score;
}

}  // namespace relight::stages
