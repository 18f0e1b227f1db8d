#include "stages/integrate.h"

#include <cassert>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "math/near_light.h"
#include "stages/params.h"
#include "stages/voronoi.h"
#include "stages/shared_params.h"

namespace relight::stages {

using artifacts::CellMap;
using artifacts::LightSet;
using artifacts::read_cell_map;
using artifacts::read_light_set;
using artifacts::Weights;
using artifacts::write_weights;

namespace {

void apply_intensities(Weights& wt, const LightSet& lights, IntensityUse use) {
  if (use == IntensityUse::ignore) return;
  for (int k = 0; k < wt.rotations; ++k)
    for (int i = 0; i < wt.lights; ++i)
      for (int c = 0; c < 3; ++c) {
        double& v = wt.w[(static_cast<std::size_t>(k) * wt.lights + i) * 3 + c];
        v = use == IntensityUse::divide ? v / lights.intensities[i][c]
                                        : v * lights.intensities[i][c];
      }
}

/// Adds the map over cells shifted by `shift` columns into rotation k's weights.
void accumulate(const Image& env, const CellMap& cells, const std::vector<float>& factor,
                const std::vector<double>& row_sr, int shift, double* wk) {
  const int w = env.width;
  for (int j = 0; j < env.height; ++j) {
    const float* row = env.pixel(0, j);
    const std::size_t base = static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      int q = i + shift;
      if (q >= w) q -= w;
      const std::size_t qq = base + static_cast<std::size_t>(q);
      const double s = row_sr[j] * factor[qq];
      double* dst = wk + static_cast<std::size_t>(cells.cell[qq]) * 3;
      dst[0] += s * row[i * 3 + 0];
      dst[1] += s * row[i * 3 + 1];
      dst[2] += s * row[i * 3 + 2];
    }
  }
}

Weights empty_weights(const LightSet& lights, const std::vector<double>& angles_deg) {
  Weights wt;
  wt.rotations = static_cast<int>(angles_deg.size());
  wt.lights = static_cast<int>(lights.directions.size());
  wt.angles_deg = angles_deg;
  wt.w.assign(static_cast<std::size_t>(wt.rotations) * wt.lights * 3, 0.0);
  return wt;
}

}  // namespace

/// Per-pixel factor of the integration kind for pixels sampled at offset u_offset, each
/// relative to the light of its cell. The Gaussians keep the env map's energy (issue 14): in
/// each cell the kernel is a weighting of the cell's radiance, so it is scaled to
///   f(p) = G(p) * Omega_cell / sum_{q in cell} G(q) dOmega(q),
/// and a constant map integrates to exactly the cell's solid angle, as with point integration,
/// whatever sigma or variance (the thesis's 1 / (2 pi var) and a peak below 1 cancel). G is
/// taken relative to its largest value in the cell (a log-space shift), so a kernel far
/// narrower than a pixel never underflows to an all-zero cell: it tends to the radiance of the
/// pixel nearest the light times the cell's solid angle.
std::vector<float> kernel_factors(const CellMap& cells, const LightSet& lights, double u_offset,
                                 const IntegrateOptions& o) {
  const int w = cells.width, h = cells.height;
  std::vector<float> f(cells.cell.size(), 1.0f);
  if (o.kind == IntegrationKind::point) return f;
  std::vector<math::LatLongCoord> centre;
  for (const auto& d : lights.directions)
    centre.push_back(math::latlong_coord_from_direction(d, w, h));
  const double inv_two_var = 1.0 / (2.0 * o.pixel_variance);
  const double inv_sigma2 = 1.0 / (o.angular_sigma * o.angular_sigma);
  // log G per pixel (the exponent), and its maximum per cell.
  std::vector<double> log_g(cells.cell.size());
  std::vector<double> peak(lights.directions.size(), -std::numeric_limits<double>::infinity());
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t q = static_cast<std::size_t>(j) * w + i;
      const int cell = cells.cell[q];
      const double u = i + 0.5 + u_offset, v = j + 0.5;
      if (o.kind == IntegrationKind::gaussian_pixel) {
        double dx = std::remainder(u - centre[cell].u, static_cast<double>(w));
        double dy = v - centre[cell].v;
        log_g[q] = -(dx * dx + dy * dy) * inv_two_var;
      } else {
        math::Vec3 d = math::direction_from_latlong_coord({u, v}, w, h);
        double c = math::dot(d, lights.directions[cell]);
        log_g[q] = (c - 1.0) * inv_sigma2;
      }
      peak[static_cast<std::size_t>(cell)] = std::max(peak[static_cast<std::size_t>(cell)], log_g[q]);
    }
  }
  const auto row_sr = math::latlong_row_solid_angles(w, h);
  std::vector<double> cell_sr(lights.directions.size(), 0.0), kernel_sr(cell_sr.size(), 0.0);
  std::vector<double> g(cells.cell.size());
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const std::size_t q = static_cast<std::size_t>(j) * w + i;
      const auto cell = static_cast<std::size_t>(cells.cell[q]);
      g[q] = std::exp(log_g[q] - peak[cell]);
      cell_sr[cell] += row_sr[static_cast<std::size_t>(j)];
      kernel_sr[cell] += g[q] * row_sr[static_cast<std::size_t>(j)];
    }
  for (std::size_t q = 0; q < f.size(); ++q) {
    const auto cell = static_cast<std::size_t>(cells.cell[q]);
    f[q] = static_cast<float>(kernel_sr[cell] > 0.0 ? g[q] * cell_sr[cell] / kernel_sr[cell] : 1.0);
  }
  return f;
}

Weights integrate_weights(const Image& envmap, const LightSet& lights,
                          const std::vector<double>& angles_deg, const IntegrateOptions& options,
                          const CellMap* base_cells) {
  assert(envmap.channels == 3 && !lights.directions.empty());
  const int w = envmap.width, h = envmap.height;
  Weights wt = empty_weights(lights, angles_deg);
  const auto row_sr = math::latlong_row_solid_angles(w, h);
  struct Offset {
    CellMap cells;
    std::vector<float> factor;
  };
  // Rotations grouped by their sub-pixel fraction (rounded to 1e-9 px, far below anything
  // visible), so each distinct fraction's cells are computed once.
  std::map<long long, Offset> by_fraction;
  for (int k = 0; k < wt.rotations; ++k) {
    double s = angles_deg[k] / 360.0 * w;
    double n = std::floor(s);
    double f = s - n;
    long long key = std::llround(f * 1e9);
    if (key >= 1000000000LL) {
      key = 0;
      n += 1;
    }
    int shift = static_cast<int>(std::fmod(n, static_cast<double>(w)));
    if (shift < 0) shift += w;
    auto it = by_fraction.find(key);
    if (it == by_fraction.end()) {
      const double u_offset = static_cast<double>(key) * 1e-9;
      Offset o;
      if (key == 0 && base_cells) {
        assert(base_cells->width == w && base_cells->height == h);
        o.cells = *base_cells;
      } else {
        o.cells = voronoi_cells(lights, w, h, u_offset);
      }
      o.factor = kernel_factors(o.cells, lights, u_offset, options);
      it = by_fraction.emplace(key, std::move(o)).first;
    }
    accumulate(envmap, it->second.cells, it->second.factor, row_sr, shift,
               wt.w.data() + static_cast<std::size_t>(k) * wt.lights * 3);
  }
  share_same_direction_weights(wt, lights);  // repeated pictures: merged (voronoi.h)
  apply_intensities(wt, lights, options.intensities);
  return wt;
}

Weights integrate_weights_near(const Image& envmap, const LightSet& lights,
                               const std::vector<double>& angles_deg,
                               const IntegrateOptions& options, int grid,
                               const CellMap* base_cells) {
  assert(lights.near && grid >= 2);
  Weights wt = integrate_weights(envmap, lights, angles_deg, options, base_cells);
  const math::NearLights& near = *lights.near;
  const math::NearGeometry& g = near.geometry;
  artifacts::WeightAnchors an;
  an.grid_x = an.grid_y = grid;
  an.geometry = g;
  an.x0 = g.centre_x - 0.5 * g.view_width;
  an.x1 = g.centre_x + 0.5 * g.view_width;
  an.y0 = g.centre_y - 0.5 * g.view_width;
  an.y1 = g.centre_y + 0.5 * g.view_width;
  const std::size_t n = lights.directions.size();
  for (int ay = 0; ay < grid; ++ay)
    for (int ax = 0; ax < grid; ++ax) {
      const double x = an.x0 + (an.x1 - an.x0) * ax / (grid - 1);
      const double y = an.y1 - (an.y1 - an.y0) * ay / (grid - 1);
      const math::Vec3 at = math::object_point(g, x, y);
      LightSet la;
      la.intensities = lights.intensities;
      std::vector<double> gain(n);
      for (std::size_t i = 0; i < n; ++i) {
        const math::NearSample s = math::near_sample(near.positions[i], near.reference_distances[i],
                                                     near.reference_directions[i], at);
        la.directions.push_back(s.direction);
        gain[i] = s.gain;
      }
      const Weights wa = integrate_weights(envmap, la, angles_deg, options);
      for (int k = 0; k < wa.rotations; ++k)
        for (std::size_t i = 0; i < n; ++i)
          for (int c = 0; c < 3; ++c) an.w.push_back(wa.at(k, static_cast<int>(i), c) / gain[i]);
    }
  wt.anchors = std::move(an);
  return wt;
}

Weights weights_rotating_map(const Image& envmap, const LightSet& lights,
                             const std::vector<double>& angles_deg,
                             const IntegrateOptions& options) {
  assert(envmap.channels == 3 && !lights.directions.empty());
  Weights wt = empty_weights(lights, angles_deg);
  const auto row_sr = math::latlong_row_solid_angles(envmap.width, envmap.height);
  CellMap cells = voronoi_cells(lights, envmap.width, envmap.height);
  std::vector<float> factor = kernel_factors(cells, lights, 0.0, options);
  for (int k = 0; k < wt.rotations; ++k) {
    Image rotated = math::rotate_latlong_y(envmap, angles_deg[k] * math::kPi / 180.0);
    accumulate(rotated, cells, factor, row_sr, 0,
               wt.w.data() + static_cast<std::size_t>(k) * wt.lights * 3);
  }
  share_same_direction_weights(wt, lights);  // repeated pictures: merged (voronoi.h)
  apply_intensities(wt, lights, options.intensities);
  return wt;
}

IntegrateOptions read_integrate_options(ParamReader& p) {
  IntegrateOptions o;
  const std::string kind = p.choice("kind");  // gaussian is gaussian_angular
  o.kind = kind == "point"            ? IntegrationKind::point
           : kind == "gaussian_pixel" ? IntegrationKind::gaussian_pixel
                                      : IntegrationKind::gaussian_angular;
  o.pixel_variance = p.number("variance");
  o.angular_sigma = p.number("sigma") * math::kPi / 180.0;
  const std::string use = p.choice("intensities");
  o.intensities = use == "divide"     ? IntensityUse::divide
                  : use == "multiply" ? IntensityUse::multiply
                                      : IntensityUse::ignore;
  return o;
}

namespace {
constexpr SlotDecl kIntegrateInputs[] = {
    {"lights", Arity::one, ArtifactType::directions},
    {"cells", Arity::one, ArtifactType::cells},
    {"envmap", Arity::one, ArtifactType::envmap},
};
constexpr OutputDecl kIntegrateOutputs[] = {
    {"weights", "weights.rla", ArtifactType::weights},
    {"angles", "weights.json", ArtifactType::angles},
};
constexpr ParamDecl kIntegrateParams[] = {
    user_param(kIntegrationKindParam),
    user_param(kIntegrationVarianceParam),
    user_param(kIntegrationSigmaParam),
    user_param(kIntegrationIntensitiesParam),
    {.name = "rotations_deg",
     .type = ParamType::array,
     .doc = "Rotations of the env map about +y, degrees (render.rotations)."},
    {.name = "near_grid",
     .type = ParamType::integer,
     .default_json = "4",
     .lo = 2,
     .hi = 32,
     .doc = "Near lights: anchors per side of the grid of per-anchor weights."},
};
}  // namespace

RELIGHT_STAGE_KIND(integrate) = {
    "integrate", 1, kIntegrateInputs, kIntegrateOutputs, kIntegrateParams, run_integrate};

void run_integrate(const StageIO& io) {
  ParamReader p(relight_stage_kind_integrate, io.params);
  const IntegrateOptions o = read_integrate_options(p);
  std::vector<double> angles{0.0};
  const auto& r = p.raw("rotations_deg");
  if (!r.is_null()) {
    if (!r.is_array() || r.empty())
      fail("integrate: 'rotations_deg' must be a non-empty list of degrees, found {}", r.dump());
    angles.clear();
    for (const auto& a : r) {
      if (!a.is_number() || !std::isfinite(a.get<double>()))
        fail("integrate: 'rotations_deg' must hold finite numbers, found {}", a.dump());
      angles.push_back(a.get<double>());
    }
  }
  const int near_grid = p.integer("near_grid");
  p.finish();
  const LightSet lights = read_light_set(io.input("lights"));
  const Image env = io::read_image(io.input("envmap"));
  if (env.channels != 3)
    fail("{}: expected an RGB env map, found {} channels", io.input("envmap").string(),
         env.channels);
  CellMap cells = read_cell_map(io.input("cells"), static_cast<int>(lights.directions.size()));
  if (cells.width != env.width || cells.height != env.height)
    fail("{}: cells are {}x{} but the env map is {}x{}", io.input("cells").string(), cells.width,
         cells.height, env.width, env.height);
  Weights wt = lights.near ? integrate_weights_near(env, lights, angles, o, near_grid, &cells)
                           : integrate_weights(env, lights, angles, o, &cells);
  write_weights(io.output_dir, wt);
}

}  // namespace relight::stages
