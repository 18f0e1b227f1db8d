#include "stages/basis_fit.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "artifacts/basis.h"
#include "base/parallel.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/near_light.h"
#include "math/ridge.h"
#include "stages/relight.h"
#include "stages/stack.h"

namespace relight::stages {

using artifacts::LightSet;
using artifacts::Stack;
using artifacts::StackView;

void gather_samples(const StackView& stack, const LightSet& lights, std::size_t p0,
                    std::size_t count, float* out) {
  const int n = stack.images;
  const std::size_t s = stack.stored_pixels();
  std::vector<float> run(count);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const std::size_t at = (static_cast<std::size_t>(i) * 3 + c) * s + p0;
      const float* src = nullptr;
      if (stack.dtype == io::DType::f32) {
        src = stack.f32 + at;
      } else {
        stack.widen(at, count, run.data());
        src = run.data();
      }
      const float inv = static_cast<float>(1.0 / lights.intensities[i][c]);
      for (std::size_t q = 0; q < count; ++q) out[(q * n + i) * 3 + c] = src[q] * inv;
    }
}

std::string basis_degeneracy(const math::LightBasis& basis, const LightSet& lights) {
  const int n = static_cast<int>(lights.directions.size());
  const int j = basis.terms();
  std::vector<double> a(static_cast<std::size_t>(n) * j);
  for (int i = 0; i < n; ++i) basis.eval(lights.directions[i], &a[static_cast<std::size_t>(i) * j]);
  const int rank = math::design_rank(a, n, j);
  if (rank >= j) return "";
  int facing = 0;
  for (const auto& d : lights.directions) facing += d.z > 0;
  std::string cause;
  if (n < j)
    cause = fmt::format(" (it needs at least {} lights)", j);
  else if (basis.model == math::BasisModel::hsh && facing < n)
    cause = fmt::format(
        " (only {} of them face the camera's hemisphere, z > 0, where hsh is defined)", facing);
  else
    cause = " (the directions are degenerate, e.g. all in one plane)";
  return fmt::format("the {} light{} determine only {} of the {} {} terms{}", n, n == 1 ? "" : "s",
                     rank, j, basis.name(), cause);
}

namespace {

/// Coefficient planes laid out as the stack, in its precision (f32 for a u8 stack: fitted
/// coefficients are not codes).
Stack empty_like(const StackView& v, int images) {
  std::vector<std::uint32_t> idx;
  if (v.compacted()) idx.assign(v.pixel_index, v.pixel_index + v.stored);
  return Stack::in_memory(images, v.width, v.height,
                          v.dtype == io::DType::f16 ? io::DType::f16 : io::DType::f32,
                          std::move(idx));
}

/// The image pixel (row-major) of stored pixel q.
std::size_t image_pixel(const StackView& v, std::size_t q) {
  return v.compacted() ? v.pixel_index[q] : q;
}

/// The planes[(t * 3 + c) * P + pixel] of `terms` terms as a stack like `like`.
Stack stack_from_planes(const StackView& like, int terms, const std::vector<float>& planes) {
  Stack out = empty_like(like, terms);
  for (int t = 0; t < terms; ++t)
    out.set_planar(t, planes.data() + static_cast<std::size_t>(t) * 3 * like.pixels());
  return out;
}

/// Near lights (math/near_light.h): every pixel is fitted with its own light directions and
/// its samples divided by each light's inverse-square gain there. `fit_pixel(dirs, y, out)`
/// fits one pixel's N x 3 samples y (intensities and gains divided out) into out[t * 3 + c].
template <typename FitPixel>
Stack fit_near(const StackView& stack, const LightSet& lights, int terms,
               const FitPixel& fit_pixel) {
  const int n = stack.images;
  const std::size_t s = stack.stored_pixels();
  const std::size_t p = stack.pixels();
  std::vector<float> planes(static_cast<std::size_t>(terms) * 3 * p, 0.0f);
  constexpr std::size_t kTile = 1024;
  std::vector<float> y(kTile * n * 3);
  for (std::size_t p0 = 0; p0 < s; p0 += kTile) {
    const std::size_t t = std::min(kTile, s - p0);
    gather_samples(stack, lights, p0, t, y.data());
    parallel_for(t, 64, [&](std::size_t begin, std::size_t end) {
      std::vector<math::Vec3> dirs;
      std::vector<double> gains;
      std::vector<float> yq(static_cast<std::size_t>(n) * 3);
      std::vector<double> coeffs(static_cast<std::size_t>(terms) * 3);
      for (std::size_t q = begin; q < end; ++q) {
        const std::size_t pix = image_pixel(stack, p0 + q);
        math::near_samples_at_pixel(*lights.near, stack.width, stack.height,
                                    static_cast<int>(pix % static_cast<std::size_t>(stack.width)),
                                    static_cast<int>(pix / static_cast<std::size_t>(stack.width)),
                                    dirs, gains);
        for (int i = 0; i < n; ++i)
          for (int c = 0; c < 3; ++c) {
            const std::size_t at = static_cast<std::size_t>(i) * 3 + c;
            yq[at] = static_cast<float>(y[(q * n) * 3 + at] / gains[static_cast<std::size_t>(i)]);
          }
        fit_pixel(dirs, yq.data(), coeffs.data());
        for (int term = 0; term < terms; ++term)
          for (int c = 0; c < 3; ++c)
            planes[(static_cast<std::size_t>(term) * 3 + c) * p + pix] =
                static_cast<float>(coeffs[static_cast<std::size_t>(term) * 3 + c]);
      }
    });
  }
  return stack_from_planes(stack, terms, planes);
}

}  // namespace

Stack fit_linear_basis_near(const StackView& stack, const LightSet& lights,
                            const math::LightBasis& basis, double lambda, const std::string& what) {
  const int n = stack.images;
  const int j = basis.terms();
  auto design = [&](const std::vector<math::Vec3>& dirs) {
    std::vector<double> a(static_cast<std::size_t>(n) * j);
    for (int i = 0; i < n; ++i) basis.eval(dirs[static_cast<std::size_t>(i)], &a[static_cast<std::size_t>(i) * j]);
    return a;
  };
  std::string why;
  // The reference directions' pseudo-inverse: the fallback of a pixel whose own directions
  // do not determine the basis (e.g. a light in its plane).
  const std::vector<double> p_ref = math::ridge_pseudo_inverse(design(lights.directions), n, j,
                                                               lambda, &why);
  if (p_ref.empty()) fail("{}: {}", what, why);
  return fit_near(stack, lights, j, [&](const std::vector<math::Vec3>& dirs, const float* y,
                                        double* out) {
    std::vector<double> pinv = math::ridge_pseudo_inverse(design(dirs), n, j, lambda);
    const std::vector<double>& pm = pinv.empty() ? p_ref : pinv;
    for (int t = 0; t < j; ++t)
      for (int c = 0; c < 3; ++c) {
        double sum = 0.0;
        for (int i = 0; i < n; ++i)
          sum += pm[static_cast<std::size_t>(t) * n + i] * y[static_cast<std::size_t>(i) * 3 + c];
        out[t * 3 + c] = sum;
      }
  });
}

Stack fit_linear_basis(const StackView& stack, const LightSet& lights,
                       const math::LightBasis& basis, double lambda, const std::string& what) {
  if (lights.near) return fit_linear_basis_near(stack, lights, basis, lambda, what);
  const int n = stack.images;
  const int j = basis.terms();
  std::vector<double> a(static_cast<std::size_t>(n) * j);
  for (int i = 0; i < n; ++i) basis.eval(lights.directions[i], &a[static_cast<std::size_t>(i) * j]);
  std::string why;
  const std::vector<double> p = math::ridge_pseudo_inverse(a, n, j, lambda, &why);
  if (p.empty()) fail("{}: {}", what, why);
  FrameWeights fw;
  fw.frames = j;
  fw.lights = n;
  fw.scale.assign(static_cast<std::size_t>(j), 1.0);
  for (int c = 0; c < 3; ++c) {
    fw.plane[c].resize(static_cast<std::size_t>(j) * n);
    for (int t = 0; t < j; ++t)
      for (int i = 0; i < n; ++i)
        fw.plane[c][static_cast<std::size_t>(t) * n + i] =
            static_cast<float>(p[static_cast<std::size_t>(t) * n + i] / lights.intensities[i][c]);
  }
  Stack out = empty_like(stack, j);
  relight_frames(stack, fw, default_block_bytes(stack), [&](int first, int count, const float* f) {
    for (int b = 0; b < count; ++b)
      out.set_planar(first + b, f + static_cast<std::size_t>(b) * stack.row_elements());
  });
  return out;
}

Stack fit_lambertian_basis(const StackView& stack, const LightSet& lights,
                           const math::LambertianFitOptions& options) {
  if (lights.near)
    return fit_near(stack, lights, math::kLambertianTerms,
                    [&](const std::vector<math::Vec3>& dirs, const float* y, double* out) {
                      std::vector<int> order;
                      math::fit_lambertian_pixel(dirs, y, options, out, order);
                    });
  const int n = stack.images;
  const std::size_t s = stack.stored_pixels();
  const std::size_t p = stack.pixels();
  std::vector<float> planes(static_cast<std::size_t>(math::kLambertianTerms) * 3 * p, 0.0f);
  constexpr std::size_t kTile = 4096;
  std::vector<float> y(kTile * n * 3);
  std::vector<int> order;
  double coeffs[math::kLambertianTerms * 3];
  for (std::size_t p0 = 0; p0 < s; p0 += kTile) {
    const std::size_t t = std::min(kTile, s - p0);
    gather_samples(stack, lights, p0, t, y.data());
    for (std::size_t q = 0; q < t; ++q) {
      math::fit_lambertian_pixel(lights.directions, y.data() + q * n * 3, options, coeffs, order);
      const std::size_t pix = stack.compacted() ? stack.pixel_index[p0 + q] : p0 + q;
      for (int term = 0; term < math::kLambertianTerms; ++term)
        for (int c = 0; c < 3; ++c)
          planes[(static_cast<std::size_t>(term) * 3 + c) * p + pix] =
              static_cast<float>(coeffs[term * 3 + c]);
    }
  }
  Stack out = empty_like(stack, math::kLambertianTerms);
  for (int term = 0; term < math::kLambertianTerms; ++term)
    out.set_planar(term, planes.data() + static_cast<std::size_t>(term) * 3 * p);
  return out;
}

Stack lambertian_relight_planes(const StackView& c) {
  std::vector<std::uint32_t> idx;
  if (c.compacted()) idx.assign(c.pixel_index, c.pixel_index + c.stored);
  Stack out = Stack::in_memory(math::kLambertianRelightTerms, c.width, c.height, io::DType::f32,
                               std::move(idx));
  const std::size_t s = c.stored_pixels();
  std::vector<float> in(static_cast<std::size_t>(math::kLambertianTerms) * 3 * s);
  for (int t = 0; t < math::kLambertianTerms; ++t) {
    const std::size_t row = static_cast<std::size_t>(t) * 3 * s;
    c.widen(row, 3 * s, in.data() + row);
  }
  double terms[math::kLambertianRelightTerms];
  for (int ch = 0; ch < 3; ++ch)
    for (std::size_t q = 0; q < s; ++q) {
      auto at = [&](int t) { return in[(static_cast<std::size_t>(t) * 3 + ch) * s + q]; };
      math::lambertian_relight_terms(at(0), at(1), at(2), at(3), terms);
      for (int m = 0; m < math::kLambertianRelightTerms; ++m)
        out.f32_row(m)[ch * s + q] = static_cast<float>(terms[m]);
    }
  return out;
}

void run_basis_fit(const StageIO& io, const std::string& kind, math::LightBasis basis,
                   double lambda, bool skip_degenerate,
                   const math::LambertianFitOptions& lambertian) {
  const Stack stack = map_stack_input(io);
  const StackView v = stack.view();
  const LightSet lights = artifacts::read_light_set(io.input("lights"));
  if (static_cast<int>(lights.directions.size()) != v.images)
    fail("{}: {} lights for a stack of {} images", io.input("lights").string(),
         lights.directions.size(), v.images);
  nlohmann::json j = artifacts::basis_to_json(basis);
  j["lights"] = v.images;
  j["lambda"] = lambda;
  if (lights.near) j["near_lights"] = "per-pixel directions and inverse-square gains";
  const std::string why = basis_degeneracy(basis, lights);
  if (!why.empty()) {
    if (!skip_degenerate)
      fail("{}: {}; choose a model with fewer terms (stages.basis.kind: lambertian or voronoi)",
           kind, why);
    j["skipped"] = why;
    // A placeholder, so the output exists for the planner's wiring; never mapped as a stack.
    const float zero = 0.0f;
    io::write_array(io.output("coefficients.rla"), io::ArrayHeader{io::DType::f32, {1}}, &zero);
    write_file_atomic(io.output("basis.json"), j.dump(1));
    return;
  }
  Stack coeffs = basis.model == math::BasisModel::lambertian
                     ? fit_lambertian_basis(v, lights, lambertian)
                     : fit_linear_basis(v, lights, basis, lambda, kind);
  if (basis.model == math::BasisModel::lambertian) {
    j["drop_dark"] = lambertian.drop_dark;
    j["drop_bright"] = lambertian.drop_bright;
  }
  artifacts::write_stack(io.output("coefficients.rla"), coeffs);
  write_file_atomic(io.output("basis.json"), j.dump(1));
}

}  // namespace relight::stages
