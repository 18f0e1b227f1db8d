#include "math/basis_projection.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include "math/lambertian.h"
#include "math/latlong.h"
#include "math/ridge.h"
#include "math/sphere.h"

namespace relight::math {

double sampling_radius(const std::vector<Vec3>& lights) {
  if (lights.size() < 2) return kPi / 2;
  double r = 0;
  for (double a : nearest_neighbour_angles(lights)) r = std::max(r, a);
  return std::max(r, kPi / 180.0);
}

namespace {

/// `count` normals spread evenly over the sphere (Fibonacci lattice).
std::vector<Vec3> fibonacci_normals(int count) {
  std::vector<Vec3> out;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int s = 0; s < count; ++s) {
    const double y = 1.0 - 2.0 * (s + 0.5) / count;
    const double rad = std::sqrt(std::max(0.0, 1.0 - y * y));
    out.push_back({rad * std::cos(golden * s), y, rad * std::sin(golden * s)});
  }
  return out;
}

/// One env-map sample seen from the lights: its radiance times solid angle, its fade g, the
/// direction the basis is evaluated at and its nearest light.
struct Sample {
  double l[3];
  Vec3 dir;
  int nearest;
};

}  // namespace

std::vector<ProjectedLight> project_envmap(const Image& envmap,
                                           const std::vector<double>& angles_rad,
                                           const LightBasis& basis, const std::vector<Vec3>& lights,
                                           const std::vector<std::array<double, 3>>& intensities,
                                           OutsideLight outside) {
  assert(envmap.channels == 3 && !lights.empty() && intensities.size() == lights.size());
  const bool lambertian = basis.model == BasisModel::lambertian;
  const int j_terms = lambertian ? kLambertianRelightTerms : basis.terms();
  const double r = sampling_radius(lights);
  const double cos_r = std::cos(r);
  const std::vector<double> row_sr = latlong_row_solid_angles(envmap.width, envmap.height);
  // Lambertian: the monomial fit of the irradiance at the sample normals.
  const std::vector<Vec3> normals = lambertian ? fibonacci_normals(256) : std::vector<Vec3>{};
  std::vector<double> mono_pinv;
  if (lambertian) {
    constexpr int m = kQuadraticMonomials;
    std::vector<double> a(normals.size() * m);
    for (std::size_t s = 0; s < normals.size(); ++s) quadratic_monomials(normals[s], &a[s * m]);
    mono_pinv = ridge_pseudo_inverse(a, static_cast<int>(normals.size()), m, 1e-6);
    if (mono_pinv.empty()) throw std::logic_error("project_envmap: the monomial fit is singular");
  }
  std::vector<ProjectedLight> out;
  std::vector<Sample> samples;
  std::vector<double> terms(static_cast<std::size_t>(std::max(j_terms, 1)));
  for (double angle : angles_rad) {
    samples.clear();
    ProjectedLight p;
    p.weights.assign(static_cast<std::size_t>(j_terms) * 3, 0.0);
    double alpha_sum[3] = {0, 0, 0};
    for (int y = 0; y < envmap.height; ++y)
      for (int x = 0; x < envmap.width; ++x) {
        const Vec3 w = rotate_y(latlong_pixel_direction(x, y, envmap.width, envmap.height), angle);
        int best = 0;
        double best_dot = -2;
        for (std::size_t i = 0; i < lights.size(); ++i) {
          const double d = dot(w, lights[i]);
          if (d > best_dot) {
            best_dot = d;
            best = static_cast<int>(i);
          }
        }
        double g = 1.0;
        Vec3 at = w;
        if (best_dot < cos_r) {
          if (outside == OutsideLight::nearest) {
            at = lights[best];
          } else {
            const double theta = std::acos(std::clamp(best_dot, -1.0, 1.0));
            g = std::clamp((2 * r - theta) / r, 0.0, 1.0);
          }
        }
        Sample s;
        for (int c = 0; c < 3; ++c) {
          const double l = envmap.at(x, y, c) * row_sr[y];
          alpha_sum[c] += l / intensities[best][c];
          s.l[c] = l * g;
        }
        if (g <= 0 || (s.l[0] == 0 && s.l[1] == 0 && s.l[2] == 0)) continue;
        s.dir = at;
        s.nearest = best;
        samples.push_back(s);
      }
    p.alpha = std::max({alpha_sum[0], alpha_sum[1], alpha_sum[2]});
    if (lambertian) {
      std::vector<double> e(normals.size() * 3, 0.0);
      double ambient[3] = {0, 0, 0};
      for (const Sample& s : samples) {
        for (int c = 0; c < 3; ++c) ambient[c] += s.l[c];
        for (std::size_t q = 0; q < normals.size(); ++q) {
          const double cosine = dot(normals[q], s.dir);
          if (cosine <= 0) continue;
          for (int c = 0; c < 3; ++c) e[q * 3 + c] += s.l[c] * cosine;
        }
      }
      for (int m = 0; m < kQuadraticMonomials; ++m)
        for (std::size_t q = 0; q < normals.size(); ++q)
          for (int c = 0; c < 3; ++c)
            p.weights[m * 3 + c] += mono_pinv[m * normals.size() + q] * e[q * 3 + c];
      for (int c = 0; c < 3; ++c) p.weights[kQuadraticMonomials * 3 + c] = ambient[c];
    } else {
      for (const Sample& s : samples) {
        basis.eval(s.dir, terms.data());
        for (int j = 0; j < j_terms; ++j)
          for (int c = 0; c < 3; ++c) p.weights[j * 3 + c] += s.l[c] * terms[j];
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace relight::math
