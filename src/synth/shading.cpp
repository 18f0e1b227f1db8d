#include "synth/shading.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "math/blas.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "synth/colour.h"
#include "base/parallel.h"

namespace relight::synth {
namespace {

constexpr double kInvPi = 1.0 / math::kPi;
// Lobe values below this fraction of the peak are skipped (their total energy is far below
// float rounding of the sums they would join).
constexpr double kLobeCutoff = 1e-7;

// The equal-angle hemisphere grid: node coordinate t in [-1, 1] -> normal.
math::Vec3 grid_normal(double u, double v) {
  const double rho = std::sqrt(u * u + v * v);
  if (rho < 1e-12) return {0.0, 0.0, 1.0};
  const double theta = rho * 0.5 * math::kPi;
  const double s = std::sin(theta) / rho;
  return {s * u, s * v, std::cos(theta)};
}

void grid_coord(const float* n, double& u, double& v) {
  const double nz = std::clamp(static_cast<double>(n[2]), -1.0, 1.0);
  const double s = std::sqrt(static_cast<double>(n[0]) * n[0] + static_cast<double>(n[1]) * n[1]);
  const double rho = std::acos(nz) / (0.5 * math::kPi);
  if (s < 1e-12) {
    u = v = 0.0;
    return;
  }
  u = rho * n[0] / s;
  v = rho * n[1] / s;
}

}  // namespace

double lobe_threshold(double exponent) {
  return exponent > 0.0 ? std::exp(std::log(kLobeCutoff) / exponent) : 0.0;
}

double phong_lobe(double exponent, double cos_r) {
  if (cos_r <= 0.0) return 0.0;
  return (exponent + 1.0) / (2.0 * math::kPi) * std::pow(cos_r, exponent);
}

namespace {

/// Pixel p (a hit) lit from unit direction l with irradiance e times gain: Lambert + the
/// pixel's Phong lobe, 0 where the light is behind the surface. One body for the directional
/// and the point-light shaders (gain 1 leaves the directional values bit for bit).
void shade_lit_pixel(const SurfaceBuffer& s, std::size_t p, const math::Vec3& l, const Rgb& e,
                     double gain, float* o) {
  const float* nf = &s.normal[3 * p];
  const math::Vec3 n{nf[0], nf[1], nf[2]};
  const double cn = math::dot(n, l);
  if (cn <= 0.0) {
    o[0] = o[1] = o[2] = 0.0f;
    return;
  }
  const math::Vec3 r = reflect(kViewDirection, n);
  const double spec =
      phong_lobe(s.exponents[static_cast<std::size_t>(s.lobe[p])], math::dot(r, l));
  for (int c = 0; c < 3; ++c) {
    const double kd = s.albedo[3 * p + c];
    const double ks = s.specular[3 * p + c];
    o[c] = static_cast<float>((kd * kInvPi * cn + ks * spec) * comp(e, c) * gain);
  }
}

}  // namespace

Image shade_directional(const SurfaceBuffer& s, const math::Vec3& wi, const Rgb& e,
                        const Rgb& background) {
  Image out(s.width, s.height, 3);
  const math::Vec3 l = math::normalize(wi);
  parallel_for(s.pixel_count(), 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      float* o = &out.data[3 * p];
      if (!s.hit(p)) {
        o[0] = static_cast<float>(background.x);
        o[1] = static_cast<float>(background.y);
        o[2] = static_cast<float>(background.z);
        continue;
      }
      shade_lit_pixel(s, p, l, e, 1.0, o);
    }
  });
  return out;
}

Image shade_point(const Scene& scene, const SurfaceBuffer& s, const math::Vec3& position,
                  double reference_distance, const Rgb& e, const Rgb& background) {
  Image out(s.width, s.height, 3);
  parallel_for(s.pixel_count(), 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      float* o = &out.data[3 * p];
      if (!s.hit(p)) {
        o[0] = static_cast<float>(background.x);
        o[1] = static_cast<float>(background.y);
        o[2] = static_cast<float>(background.z);
        continue;
      }
      double x = 0, y = 0;
      pixel_world_xy(scene, static_cast<double>(p % static_cast<std::size_t>(s.width)),
                     static_cast<double>(p / static_cast<std::size_t>(s.width)), x, y);
      const math::Vec3 d = position - math::Vec3{x, y, s.depth[p]};
      const double r = std::max(math::length(d), 1e-6 * reference_distance);
      const math::Vec3 l = math::normalize(d);
      const double gain = (reference_distance / r) * (reference_distance / r);
      shade_lit_pixel(s, p, l, e, gain, o);
    }
  });
  return out;
}

void check_envmap(const Image& map, const std::string& name) {
  if (map.channels != 3) {
    fail("{}: expected a 3-channel (RGB) lat-long env map, found {} channel(s)", name,
         map.channels);
  }
  if (map.width < 2 || map.height < 1) {
    fail("{}: expected a lat-long env map of at least 2x1 pixels, found {}x{}", name, map.width,
         map.height);
  }
  for (int j = 0; j < map.height; ++j) {
    for (int i = 0; i < map.width; ++i) {
      const float* px = map.pixel(i, j);
      for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(px[c]) || px[c] < 0.0f) {
          fail("{}: expected finite non-negative radiance, found {} at pixel ({}, {}) channel {}",
               name, px[c], i, j, "RGB"[c]);
        }
      }
    }
  }
}

EnvLighting::EnvLighting(const Image& map, double rotation, const std::string& name) {
  check_envmap(map, name);
  std::vector<float> xs, ys, zs;
  for (int j = 0; j < map.height; ++j) {
    const double sa = math::latlong_pixel_solid_angle(j, map.width, map.height);
    for (int i = 0; i < map.width; ++i) {
      const float* px = map.pixel(i, j);
      if (px[0] == 0.0f && px[1] == 0.0f && px[2] == 0.0f) continue;
      const math::Vec3 d =
          math::rotate_y(math::latlong_pixel_direction(i, j, map.width, map.height), rotation);
      xs.push_back(static_cast<float>(d.x));
      ys.push_back(static_cast<float>(d.y));
      zs.push_back(static_cast<float>(d.z));
      for (int c = 0; c < 3; ++c) radiance_sa_.push_back(static_cast<float>(px[c] * sa));
    }
  }
  directions_t_ = xs;
  directions_t_.insert(directions_t_.end(), ys.begin(), ys.end());
  directions_t_.insert(directions_t_.end(), zs.begin(), zs.end());
}

void integrate_normals(const EnvLighting& env, const float* normals, std::size_t m,
                       const std::vector<double>& exponents, std::vector<float>& irradiance,
                       std::vector<std::vector<float>>& specular) {
  irradiance.assign(3 * m, 0.0f);
  specular.assign(exponents.size(), std::vector<float>(3 * m, 0.0f));
  const int k = env.count();
  if (k == 0 || m == 0) return;
  const float* dt = env.directions_t().data();
  const float* lsa = env.radiance_sa().data();
  std::vector<double> thresholds;
  for (double e : exponents) thresholds.push_back(lobe_threshold(e));
  constexpr std::size_t kBlock = 64;
  const std::size_t blocks = (m + kBlock - 1) / kBlock;
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    std::vector<float> cos_n(kBlock * static_cast<std::size_t>(k));
    std::vector<float> cos_r(kBlock * static_cast<std::size_t>(k));
    std::vector<float> weight(kBlock * static_cast<std::size_t>(k));
    std::vector<float> mirrors(3 * kBlock);
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t first = b * kBlock;
      const int rows = static_cast<int>(std::min(kBlock, m - first));
      const float* nb = normals + 3 * first;
      math::gemm_f32(rows, k, 3, 1.0f, nb, 3, dt, k, 0.0f, cos_n.data(), k);
      for (int r = 0; r < rows; ++r) {
        const math::Vec3 n{nb[3 * r], nb[3 * r + 1], nb[3 * r + 2]};
        const math::Vec3 mr = reflect(kViewDirection, n);
        mirrors[3 * r] = static_cast<float>(mr.x);
        mirrors[3 * r + 1] = static_cast<float>(mr.y);
        mirrors[3 * r + 2] = static_cast<float>(mr.z);
      }
      const std::size_t count = static_cast<std::size_t>(rows) * k;
      for (std::size_t q = 0; q < count; ++q) weight[q] = std::max(cos_n[q], 0.0f);
      math::gemm_f32(rows, 3, k, 1.0f, weight.data(), k, lsa, 3, 0.0f,
                     irradiance.data() + 3 * first, 3);
      if (exponents.empty()) continue;
      math::gemm_f32(rows, k, 3, 1.0f, mirrors.data(), 3, dt, k, 0.0f, cos_r.data(), k);
      for (std::size_t l = 0; l < exponents.size(); ++l) {
        const double e = exponents[l];
        const float t = static_cast<float>(thresholds[l]);
        const double norm = (e + 1.0) / (2.0 * math::kPi);
        for (std::size_t q = 0; q < count; ++q) {
          const float c = cos_r[q];
          weight[q] = (cos_n[q] > 0.0f && c > t && c > 0.0f)
                          ? static_cast<float>(norm * std::pow(static_cast<double>(c), e))
                          : 0.0f;
        }
        math::gemm_f32(rows, 3, k, 1.0f, weight.data(), k, lsa, 3, 0.0f,
                       specular[l].data() + 3 * first, 3);
      }
    }
  });
}

Image shade_env(const SurfaceBuffer& s, const EnvLighting& env, const EnvShadeOptions& options) {
  Image out(s.width, s.height, 3);
  const std::size_t n = s.pixel_count();
  auto write = [&](std::size_t p, const float* e, const float* sp) {
    float* o = &out.data[3 * p];
    for (int c = 0; c < 3; ++c) {
      o[c] =
          static_cast<float>(s.albedo[3 * p + c] * kInvPi * e[c] + s.specular[3 * p + c] * sp[c]);
    }
  };
  for (std::size_t p = 0; p < n; ++p) {
    if (s.hit(p)) continue;
    out.data[3 * p] = static_cast<float>(options.background.x);
    out.data[3 * p + 1] = static_cast<float>(options.background.y);
    out.data[3 * p + 2] = static_cast<float>(options.background.z);
  }
  std::vector<float> irradiance;
  std::vector<std::vector<float>> specular;
  if (options.method == EnvMethod::exact) {
    std::vector<std::size_t> pixels;
    std::vector<float> normals;
    for (std::size_t p = 0; p < n; ++p) {
      if (!s.hit(p)) continue;
      pixels.push_back(p);
      normals.insert(normals.end(), &s.normal[3 * p], &s.normal[3 * p] + 3);
    }
    integrate_normals(env, normals.data(), pixels.size(), s.exponents, irradiance, specular);
    for (std::size_t q = 0; q < pixels.size(); ++q) {
      const std::size_t l = static_cast<std::size_t>(s.lobe[pixels[q]]);
      write(pixels[q], &irradiance[3 * q], &specular[l][3 * q]);
    }
    return out;
  }
  const int g = std::max(8, options.grid_size);
  std::vector<float> nodes(3 * static_cast<std::size_t>(g) * g);
  for (int y = 0; y < g; ++y) {
    for (int x = 0; x < g; ++x) {
      const math::Vec3 nn = grid_normal(-1.0 + 2.0 * x / (g - 1), -1.0 + 2.0 * y / (g - 1));
      float* d = &nodes[3 * (static_cast<std::size_t>(y) * g + x)];
      d[0] = static_cast<float>(nn.x);
      d[1] = static_cast<float>(nn.y);
      d[2] = static_cast<float>(nn.z);
    }
  }
  integrate_normals(env, nodes.data(), static_cast<std::size_t>(g) * g, s.exponents, irradiance,
                    specular);
  float e[3], sp[3];
  for (std::size_t p = 0; p < n; ++p) {
    if (!s.hit(p)) continue;
    double u = 0, v = 0;
    grid_coord(&s.normal[3 * p], u, v);
    const double gx = std::clamp((u + 1.0) * 0.5 * (g - 1), 0.0, g - 1.0);
    const double gy = std::clamp((v + 1.0) * 0.5 * (g - 1), 0.0, g - 1.0);
    const int x0 = std::min(static_cast<int>(gx), g - 2);
    const int y0 = std::min(static_cast<int>(gy), g - 2);
    const double fx = gx - x0, fy = gy - y0;
    const std::size_t i00 = static_cast<std::size_t>(y0) * g + x0;
    const std::size_t idx[4] = {i00, i00 + 1, i00 + g, i00 + g + 1};
    const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    const std::size_t l = static_cast<std::size_t>(s.lobe[p]);
    for (int c = 0; c < 3; ++c) {
      double ev = 0.0, sv = 0.0;
      for (int t = 0; t < 4; ++t) {
        ev += w[t] * irradiance[3 * idx[t] + c];
        sv += w[t] * specular[l][3 * idx[t] + c];
      }
      e[c] = static_cast<float>(ev);
      sp[c] = static_cast<float>(sv);
    }
    write(p, e, sp);
  }
  return out;
}

}  // namespace relight::synth
