#include "stages/basis_cv.h"

#include <algorithm>
#include <cmath>

#include "base/parallel.h"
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

/// The mean over the lights of sqrt(se / ref) (sqrt(se) for a light whose images are 0).
void finish_score(CvScore& score, const std::vector<double>& se, const std::vector<double>& ref) {
  const std::size_t n = se.size();
  double sum = 0;
  for (std::size_t t = 0; t < n; ++t)
    sum += ref[t] > 0 ? std::sqrt(se[t] / ref[t]) : std::sqrt(se[t]);
  score.error = sum / static_cast<double>(n);
  score.ok = std::isfinite(score.error);
  if (!score.ok) score.skipped = "the error is not finite";
}

/// cross_validate for near lights (basis_cv.h): each sampled pixel with its own directions and
/// gains. Per pixel and fold the candidate is fitted anew; errors are summed per pixel, then
/// over the pixels in order (the same result for any thread count).
CvScore cross_validate_near(const Candidate& candidate, const LightSet& lights,
                            const std::vector<float>& samples, const CvOptions& options,
                            const PixelLights& near, double sigma) {
  CvScore score;
  score.name = candidate.name;
  const int n = static_cast<int>(lights.directions.size());
  const std::size_t nn = static_cast<std::size_t>(n);
  const std::size_t pixels = samples.size() / (nn * 3);
  const bool lambertian =
      !candidate.voronoi && candidate.basis.model == math::BasisModel::lambertian;
  const bool linear = !candidate.voronoi && !lambertian;
  struct Fold {
    FoldModel split;
    math::LightBasis basis;         // rbf: centred on the training lights
    std::vector<double> reference;  // the reference directions' pseudo-inverse (fallback)
  };
  std::vector<Fold> folds;
  for (FoldModel& f : make_folds(n, fold_count(n, options))) {
    if (f.test.empty()) continue;
    Fold fold{std::move(f), candidate.basis, {}};
    const int m = static_cast<int>(fold.split.train.size());
    if (lambertian && m < math::kLambertianTerms) {
      score.skipped = "lambertian needs at least 4 lights with one held out";
      return score;
    }
    if (linear) {
      if (fold.basis.model == math::BasisModel::rbf) {
        fold.basis.centres.clear();
        for (int i : fold.split.train) fold.basis.centres.push_back(lights.directions[i]);
        fold.basis.sigma = sigma;
      }
      const int j = fold.basis.terms();
      std::vector<double> a(static_cast<std::size_t>(m) * j);
      for (int s = 0; s < m; ++s)
        fold.basis.eval(lights.directions[fold.split.train[s]],
                        &a[static_cast<std::size_t>(s) * j]);
      std::string why;
      fold.reference = math::ridge_pseudo_inverse(a, m, j, options.lambda, &why);
      if (fold.reference.empty()) {
        score.skipped = why + " (with a light held out)";
        return score;
      }
    }
    folds.push_back(std::move(fold));
  }
  std::vector<double> se_pixel(pixels * nn, 0.0), ref_pixel(pixels * nn, 0.0);
  for_each_index(pixels, 0, [&](std::size_t q, int) {
    const math::Vec3* dir = near.directions.data() + q * nn;
    const double* gain = near.gains.data() + q * nn;
    std::vector<float> r(nn * 3);  // the pixel's reflectance: samples over the gains
    for (std::size_t i = 0; i < nn; ++i)
      for (int c = 0; c < 3; ++c)
        r[i * 3 + c] = static_cast<float>(samples[(q * nn + i) * 3 + c] / gain[i]);
    std::vector<math::Vec3> dirs;
    std::vector<float> train_y;
    std::vector<double> a, b, coeffs(static_cast<std::size_t>(math::kLambertianTerms) * 3);
    std::vector<int> order;
    for (const Fold& fold : folds) {
      const std::vector<int>& train = fold.split.train;
      const int m = static_cast<int>(train.size());
      dirs.clear();
      for (int i : train) dirs.push_back(dir[i]);
      std::vector<double> pinv;
      const int j = linear ? fold.basis.terms() : 0;
      if (linear) {
        a.assign(static_cast<std::size_t>(m) * j, 0.0);
        b.assign(static_cast<std::size_t>(j), 0.0);
        for (int s = 0; s < m; ++s) fold.basis.eval(dirs[s], &a[static_cast<std::size_t>(s) * j]);
        pinv = math::ridge_pseudo_inverse(a, m, j, options.lambda);
      }
      const std::vector<double>& pm = pinv.empty() ? fold.reference : pinv;
      if (lambertian) {
        train_y.resize(static_cast<std::size_t>(m) * 3);
        for (int s = 0; s < m; ++s)
          for (int c = 0; c < 3; ++c) train_y[s * 3 + c] = r[train[s] * 3 + c];
        math::fit_lambertian_pixel(dirs, train_y.data(), options.lambertian, coeffs.data(), order);
      }
      for (int t : fold.split.test) {
        int nearest = 0;
        if (candidate.voronoi) {
          double best_dot = -2;
          for (int s = 0; s < m; ++s) {
            const double d = math::dot(dirs[s], dir[t]);
            if (d > best_dot) {
              best_dot = d;
              nearest = s;
            }
          }
        }
        if (linear) fold.basis.eval(dir[t], b.data());
        for (int c = 0; c < 3; ++c) {
          double pred = 0;
          if (candidate.voronoi) {
            pred = r[train[nearest] * 3 + c];
          } else if (lambertian) {
            pred = math::lambertian_value(coeffs.data(), c, dir[t]);
          } else {
            for (int s = 0; s < m; ++s) {
              double row = 0;
              for (int k = 0; k < j; ++k) row += b[k] * pm[static_cast<std::size_t>(k) * m + s];
              pred += row * r[train[s] * 3 + c];
            }
          }
          pred = std::max(0.0, pred);
          // Back in image units: the held-out light's intensity and its gain at this pixel.
          const double k = lights.intensities[t][c] * gain[t];
          const double truth = r[t * 3 + c] * k;
          se_pixel[q * nn + t] += (pred * k - truth) * (pred * k - truth);
          ref_pixel[q * nn + t] += truth * truth;
        }
      }
    }
  });
  std::vector<double> se(nn, 0.0), ref(nn, 0.0);
  for (std::size_t q = 0; q < pixels; ++q)
    for (std::size_t t = 0; t < nn; ++t) {
      se[t] += se_pixel[q * nn + t];
      ref[t] += ref_pixel[q * nn + t];
    }
  finish_score(score, se, ref);
  return score;
}

}  // namespace

CvScore cross_validate(const Candidate& candidate, const LightSet& lights,
                       const std::vector<float>& samples, const CvOptions& options,
                       const PixelLights* near) {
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
  if (near != nullptr)
    return cross_validate_near(candidate, lights, samples, options, *near, sigma);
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
  finish_score(score, se, ref);
  return score;
}

}  // namespace relight::stages
