#include "stages/voronoi.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "artifacts/directions.h"
#include "base/error.h"
#include "io/envmap.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/params.h"

namespace relight::stages {

using artifacts::CellMap;
using artifacts::LightSet;
using artifacts::read_light_set;
using artifacts::write_cell_map;

CellMap voronoi_cells(const std::vector<math::Vec3>& directions, int width, int height,
                      double u_offset) {
  assert(!directions.empty() && width >= 1 && height >= 1);
  const std::size_t n = directions.size();
  // Structure of arrays in float so the inner loop vectorises; the nearest light only needs
  // the ordering of dot products, and ties closer than float precision are measure-zero.
  std::vector<float> dx(n), dy(n), dz(n);
  for (std::size_t i = 0; i < n; ++i) {
    dx[i] = static_cast<float>(directions[i].x);
    dy[i] = static_cast<float>(directions[i].y);
    dz[i] = static_cast<float>(directions[i].z);
  }
  CellMap out;
  out.width = width;
  out.height = height;
  out.cell.resize(static_cast<std::size_t>(width) * height);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      math::Vec3 w =
          math::direction_from_latlong_coord({i + 0.5 + u_offset, j + 0.5}, width, height);
      const float wx = static_cast<float>(w.x), wy = static_cast<float>(w.y),
                  wz = static_cast<float>(w.z);
      float best = -2.0f;
      std::int32_t best_i = 0;
      for (std::size_t k = 0; k < n; ++k) {
        float d = wx * dx[k] + wy * dy[k] + wz * dz[k];
        if (d > best) {
          best = d;
          best_i = static_cast<std::int32_t>(k);
        }
      }
      out.cell[static_cast<std::size_t>(j) * width + i] = best_i;
    }
  }
  return out;
}

CellMap voronoi_cells(const LightSet& lights, int width, int height, double u_offset) {
  if (lights.skipped.empty()) return voronoi_cells(lights.directions, width, height, u_offset);
  std::vector<math::Vec3> kept;
  std::vector<std::int32_t> index;  // kept light -> light index
  for (std::size_t i = 0; i < lights.directions.size(); ++i) {
    if (lights.is_skipped(i)) continue;
    kept.push_back(lights.directions[i]);
    index.push_back(static_cast<std::int32_t>(i));
  }
  CellMap cells = voronoi_cells(kept, width, height, u_offset);
  for (auto& c : cells.cell) c = index[static_cast<std::size_t>(c)];
  return cells;
}

std::vector<std::vector<std::size_t>> same_direction_groups(const LightSet& lights) {
  const std::size_t n = lights.directions.size();
  std::vector<bool> taken(n, false);
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < n; ++i) {
    if (taken[i] || lights.is_skipped(i)) continue;
    std::vector<std::size_t> g{i};
    for (std::size_t k = i + 1; k < n; ++k)
      if (!taken[k] && !lights.is_skipped(k) &&
          math::dot(lights.directions[i], lights.directions[k]) > 1.0 - 1e-12) {
        g.push_back(k);
        taken[k] = true;
      }
    if (g.size() > 1) groups.push_back(std::move(g));
  }
  return groups;
}

void share_same_direction_weights(artifacts::Weights& weights, const LightSet& lights) {
  const auto groups = same_direction_groups(lights);
  for (int k = 0; k < weights.rotations; ++k) {
    double* wk = weights.w.data() + static_cast<std::size_t>(k) * weights.lights * 3;
    for (const auto& g : groups)
      for (int c = 0; c < 3; ++c) {
        double sum = 0.0;
        for (std::size_t i : g) sum += wk[i * 3 + static_cast<std::size_t>(c)];
        for (std::size_t i : g) wk[i * 3 + static_cast<std::size_t>(c)] = sum / static_cast<double>(g.size());
      }
  }
}

Image draw_cells(const CellMap& cells, const Image& envmap,
                 const std::vector<math::Vec3>& directions) {
  assert(cells.width == envmap.width && cells.height == envmap.height);
  Image out(cells.width, cells.height, 3);
  // Tone map: scale so the 99th percentile of luminance is 1 (bright sources clip).
  std::vector<float> lum;
  lum.reserve(envmap.pixel_count());
  for (std::size_t p = 0; p < envmap.pixel_count(); ++p) {
    float s = 0;
    for (int c = 0; c < std::min(envmap.channels, 3); ++c)
      s += envmap.data[p * envmap.channels + c];
    lum.push_back(s / static_cast<float>(std::min(envmap.channels, 3)));
  }
  std::vector<float> sorted = lum;
  std::size_t q = std::min(sorted.size() - 1, sorted.size() * 99 / 100);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(q), sorted.end());
  const float scale = sorted[q] > 0 ? 1.0f / sorted[q] : 1.0f;
  for (int j = 0; j < cells.height; ++j) {
    for (int i = 0; i < cells.width; ++i) {
      const std::int32_t c0 = cells.at(i, j);
      const bool border = cells.at((i + 1) % cells.width, j) != c0 ||
                          (j + 1 < cells.height && cells.at(i, j + 1) != c0);
      for (int c = 0; c < 3; ++c) {
        float v = envmap.at(i, j, std::min(c, envmap.channels - 1)) * scale;
        out.at(i, j, c) = border ? 1.0f : std::clamp(v, 0.0f, 1.0f);
      }
    }
  }
  for (const auto& d : directions) {
    const auto px = math::latlong_pixel_from_direction(d, cells.width, cells.height);
    out.at(px.i, px.j, 0) = 1.0f;
    out.at(px.i, px.j, 1) = 0.0f;
    out.at(px.i, px.j, 2) = 0.0f;
  }
  return out;
}

namespace {
constexpr SlotDecl kVoronoiInputs[] = {
    {"lights", Arity::one, ArtifactType::directions},
    {"envmap", Arity::one, ArtifactType::envmap},
};
constexpr OutputDecl kVoronoiOutputs[] = {
    {"cells", "cells.rla", ArtifactType::cells},
    {"envmap", "envmap.exr", ArtifactType::envmap},
    {"preview", "cells.png", ArtifactType::preview},
};
constexpr ParamDecl kVoronoiParams[] = {
    {.name = "width",
     .type = ParamType::integer,
     .default_json = R"(0)",
     .lo = 0,
     .hi = 1 << 15,
     .doc = "Working resolution width, 0 for the env map's (render.working_resolution)."},
    {.name = "height",
     .type = ParamType::integer,
     .default_json = R"(0)",
     .lo = 0,
     .hi = 1 << 14,
     .doc = "Working resolution height, 0 for the env map's."},
};
}  // namespace

RELIGHT_STAGE_KIND(voronoi) = {"voronoi",      2,          kVoronoiInputs, kVoronoiOutputs,
                               kVoronoiParams, run_voronoi};

void run_voronoi(const StageIO& io) {
  ParamReader p(relight_stage_kind_voronoi, io.params);
  const int width = p.integer("width");
  const int height = p.integer("height");
  p.finish();
  if ((width == 0) != (height == 0))
    fail("voronoi: give both 'width' and 'height' of the working resolution, or neither");
  const LightSet lights = read_light_set(io.input("lights"));
  // Linear RGB whatever the file: grey/RGBA, LDR pictures (sRGB) and negatives (-> 0).
  Image env = io::read_envmap(io.input("envmap"));
  if (width > 0 && (width != env.width || height != env.height))
    env = math::resample_latlong(env, width, height);
  if (env.channels != 3) {
    Image rgb(env.width, env.height, 3);
    for (std::size_t q = 0; q < env.pixel_count(); ++q)
      for (int c = 0; c < 3; ++c)
        rgb.data[q * 3 + c] = env.data[q * env.channels + std::min(c, env.channels - 1)];
    rgb.attributes = env.attributes;
    env = std::move(rgb);
  }
  CellMap cells = voronoi_cells(lights, env.width, env.height);
  write_cell_map(io.output("cells.rla"), cells);
  io::write_image(io.output("envmap.exr"), env);
  io::write_display_png(io.output("cells.png"), draw_cells(cells, env, lights.directions));
}

}  // namespace relight::stages
