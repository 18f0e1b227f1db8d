#include "stages/integrate.h"

#include <cassert>
#include <cmath>
#include <map>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/params.h"
#include "stages/shared_params.h"

namespace relight::stages {
namespace {

/// Per-pixel factor of the integration kind for pixels sampled at offset u_offset, each
/// relative to the light of its cell.
std::vector<float> pixel_factors(const CellMap& cells, const LightSet& lights, double u_offset,
                                 const IntegrateOptions& o) {
  const int w = cells.width, h = cells.height;
  std::vector<float> f(cells.cell.size(), 1.0f);
  if (o.kind == IntegrationKind::point) return f;
  std::vector<math::LatLongCoord> centre;
  for (const auto& d : lights.directions)
    centre.push_back(math::latlong_coord_from_direction(d, w, h));
  const double inv_two_var = 1.0 / (2.0 * o.pixel_variance);
  const double norm = 1.0 / (2.0 * math::kPi * o.pixel_variance);
  const double inv_sigma2 = 1.0 / (o.angular_sigma * o.angular_sigma);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t q = static_cast<std::size_t>(j) * w + i;
      const int cell = cells.cell[q];
      const double u = i + 0.5 + u_offset, v = j + 0.5;
      if (o.kind == IntegrationKind::gaussian_pixel) {
        double dx = std::remainder(u - centre[cell].u, static_cast<double>(w));
        double dy = v - centre[cell].v;
        f[q] = static_cast<float>(norm * std::exp(-(dx * dx + dy * dy) * inv_two_var));
      } else {
        math::Vec3 d = math::direction_from_latlong_coord({u, v}, w, h);
        double c = math::dot(d, lights.directions[cell]);
        f[q] = static_cast<float>(std::exp((c - 1.0) * inv_sigma2));
      }
    }
  }
  return f;
}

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
        o.cells = voronoi_cells(lights.directions, w, h, u_offset);
      }
      o.factor = pixel_factors(o.cells, lights, u_offset, options);
      it = by_fraction.emplace(key, std::move(o)).first;
    }
    accumulate(envmap, it->second.cells, it->second.factor, row_sr, shift,
               wt.w.data() + static_cast<std::size_t>(k) * wt.lights * 3);
  }
  apply_intensities(wt, lights, options.intensities);
  return wt;
}

Weights weights_rotating_map(const Image& envmap, const LightSet& lights,
                             const std::vector<double>& angles_deg,
                             const IntegrateOptions& options) {
  assert(envmap.channels == 3 && !lights.directions.empty());
  Weights wt = empty_weights(lights, angles_deg);
  const auto row_sr = math::latlong_row_solid_angles(envmap.width, envmap.height);
  CellMap cells = voronoi_cells(lights.directions, envmap.width, envmap.height);
  std::vector<float> factor = pixel_factors(cells, lights, 0.0, options);
  for (int k = 0; k < wt.rotations; ++k) {
    Image rotated = math::rotate_latlong_y(envmap, angles_deg[k] * math::kPi / 180.0);
    accumulate(rotated, cells, factor, row_sr, 0,
               wt.w.data() + static_cast<std::size_t>(k) * wt.lights * 3);
  }
  apply_intensities(wt, lights, options.intensities);
  return wt;
}

void write_weights(const std::filesystem::path& dir, const Weights& weights) {
  std::vector<float> v(weights.w.size());
  for (std::size_t q = 0; q < v.size(); ++q) {
    v[q] = static_cast<float>(weights.w[q]);
    if (!std::isfinite(v[q]))
      fail("{}: weight {} is not finite ({})", (dir / "weights.rla").string(), q, weights.w[q]);
  }
  io::ArrayHeader h{io::DType::f32,
                    {static_cast<std::uint64_t>(weights.rotations),
                     static_cast<std::uint64_t>(weights.lights), 3}};
  io::write_array(dir / "weights.rla", h, v.data());
  nlohmann::json j;
  j["angles_deg"] = weights.angles_deg;
  write_file_atomic(dir / "weights.json", j.dump(1));
}

Weights read_weights(const std::filesystem::path& rla, const std::filesystem::path& json) {
  io::MappedArray a(rla);
  if (a.dtype() != io::DType::f32 || a.shape().size() != 3 || a.shape()[2] != 3)
    fail("{}: expected an f32 array [rotations, lights, 3]", rla.string());
  Weights wt;
  wt.rotations = static_cast<int>(a.shape()[0]);
  wt.lights = static_cast<int>(a.shape()[1]);
  wt.w.assign(a.f32(), a.f32() + a.element_count());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(json));
    wt.angles_deg = j.at("angles_deg").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    fail("{}: expected {{\"angles_deg\": [...]}}: {}", json.string(), e.what());
  }
  if (static_cast<int>(wt.angles_deg.size()) != wt.rotations)
    fail("{}: {} angles for {} rotations in {}", json.string(), wt.angles_deg.size(), wt.rotations,
         rla.string());
  return wt;
}

IntegrateOptions read_integrate_options(ParamReader& p) {
  IntegrateOptions o;
  const std::string kind =
      p.choice("kind", "point", {"point", "gaussian_pixel", "gaussian_angular"});
  o.kind = kind == "point"            ? IntegrationKind::point
           : kind == "gaussian_pixel" ? IntegrationKind::gaussian_pixel
                                      : IntegrationKind::gaussian_angular;
  o.pixel_variance = p.number_in("variance", 300.0, 1e-6, 1e12);
  o.angular_sigma = p.number_in("sigma_deg", 5.0, 1e-3, 1e6) * math::kPi / 180.0;
  const std::string use = p.choice("intensities", "divide", {"divide", "multiply", "ignore"});
  o.intensities = use == "divide"     ? IntensityUse::divide
                  : use == "multiply" ? IntensityUse::multiply
                                      : IntensityUse::ignore;
  return o;
}

void run_integrate(const StageIO& io) {
  ParamReader p("integrate", io.params);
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
  Weights wt = integrate_weights(env, lights, angles, o, &cells);
  write_weights(io.output_dir, wt);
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
    kIntegrationKindParam,
    kIntegrationVarianceParam,
    kIntegrationSigmaParam,
    kIntegrationIntensitiesParam,
    {.name = "rotations_deg",
     .type = ParamType::array,
     .doc = "Rotations of the env map about +y, degrees (render.rotations)."},
};
}  // namespace

RELIGHT_STAGE_KIND(integrate) = {
    "integrate", 1, kIntegrateInputs, kIntegrateOutputs, kIntegrateParams, run_integrate};

}  // namespace relight::stages
