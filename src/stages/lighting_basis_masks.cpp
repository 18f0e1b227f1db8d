#include "stages/lighting_basis_masks.h"

#include <fmt/format.h>

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <map>
#include <numeric>
#include <utility>

#include "artifacts/cells.h"
#include "artifacts/directions.h"
#include "artifacts/light_owners.h"
#include "artifacts/masks.h"
#include "artifacts/weights.h"
#include "base/error.h"
#include "base/files.h"
#include "io/envmap.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/integrate.h"
#include "stages/params.h"

namespace relight::stages {

using artifacts::CellMap;
using artifacts::MaskBasis;
using artifacts::read_cell_map;
using artifacts::read_light_owners;
using artifacts::Weights;
using artifacts::write_masks;
using artifacts::write_weights;

std::vector<std::uint8_t> mask_membership(const Image& mask, int width, int height,
                                          bool white_is_light) {
  std::vector<std::uint8_t> m(static_cast<std::size_t>(width) * height, 0);
  if (mask.empty()) return m;
  for (int j = 0; j < height; ++j) {
    const int mj = std::min(mask.height - 1, static_cast<int>((j + 0.5) * mask.height / height));
    for (int i = 0; i < width; ++i) {
      const int mi = std::min(mask.width - 1, static_cast<int>((i + 0.5) * mask.width / width));
      const bool white = mask.at(mi, mj, 0) > 0.5f;
      m[static_cast<std::size_t>(j) * width + i] = white == white_is_light ? 1 : 0;
    }
  }
  return m;
}

std::vector<std::uint8_t> residual_mask(const std::vector<std::vector<std::uint8_t>>& others,
                                        const std::vector<std::uint8_t>& dark, std::size_t size) {
  std::vector<std::uint8_t> r(size, 0);
  for (std::size_t p = 0; p < size; ++p) {
    bool any = false;  // A of eq. 5.10: every other mask gathered
    for (const auto& o : others) any = any || o[p] != 0;
    const bool in_dark = dark.empty() || dark[p] != 0;  // B
    r[p] = in_dark && !any ? 1 : 0;
  }
  return r;
}

namespace {
/// Mean of RGB (or the one channel) of pixel q (row-major) of a processed probe.
double probe_intensity(const Image& im, std::size_t q) {
  const float* v = im.pixel(static_cast<int>(q % static_cast<std::size_t>(im.width)),
                            static_cast<int>(q / static_cast<std::size_t>(im.width)));
  return im.channels >= 3 ? (static_cast<double>(v[0]) + v[1] + v[2]) / 3.0
                          : static_cast<double>(v[0]);
}
}  // namespace

void remove_overlap(std::vector<std::uint8_t>& mask_k, std::vector<std::uint8_t>& mask_j,
                    const Image& probe_k, const Image& probe_j) {
  if (mask_k.size() != mask_j.size()) return;
  const bool by_probe = !probe_k.empty() && !probe_j.empty() && probe_k.same_size(probe_j) &&
                        probe_k.pixel_count() == mask_k.size();
  for (std::size_t q = 0; q < mask_k.size(); ++q) {
    if (!mask_k[q] || !mask_j[q]) continue;
    if (by_probe && probe_intensity(probe_k, q) > probe_intensity(probe_j, q))
      mask_j[q] = 0;
    else
      mask_k[q] = 0;
  }
}

std::vector<MaskOverlap> make_disjoint(std::vector<std::vector<std::uint8_t>>& masks,
                                       const std::vector<Image>& probes, int skip) {
  const std::size_t n = masks.size();
  std::map<std::pair<int, int>, std::size_t> shared;
  const bool by_probe = probes.size() == n;
  const std::size_t size = masks.empty() ? 0 : masks.front().size();
  std::vector<std::size_t> members;
  for (std::size_t q = 0; q < size; ++q) {
    members.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (static_cast<int>(k) != skip && masks[k].size() == size && masks[k][q]) members.push_back(k);
    if (members.size() < 2) continue;
    std::size_t keep = members.front();
    if (by_probe)
      for (std::size_t k : members)
        if (probe_intensity(probes[k], q) > probe_intensity(probes[keep], q)) keep = k;
    for (std::size_t a = 0; a < members.size(); ++a)
      for (std::size_t b = a + 1; b < members.size(); ++b)
        ++shared[{static_cast<int>(members[a]), static_cast<int>(members[b])}];
    for (std::size_t k : members)
      if (k != keep) masks[k][q] = 0;
  }
  std::vector<MaskOverlap> out;
  for (const auto& [pair, pixels] : shared) out.push_back({pair.first, pair.second, pixels});
  return out;
}

MaskBasis make_mask_basis(std::vector<std::vector<std::uint8_t>> masks, int width, int height,
                          int dark_index) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  for (std::size_t k = 0; k < masks.size(); ++k)
    if (masks[k].size() != n)
      fail("lighting_basis: mask {} has {} pixels; the map has {}x{}", k, masks[k].size(), width,
           height);
  if (dark_index >= 0 && static_cast<std::size_t>(dark_index) < masks.size()) {
    std::vector<std::vector<std::uint8_t>> others;
    for (std::size_t k = 0; k < masks.size(); ++k)
      if (static_cast<int>(k) != dark_index) others.push_back(masks[k]);
    masks[static_cast<std::size_t>(dark_index)] =
        residual_mask(others, masks[static_cast<std::size_t>(dark_index)], n);
  }
  MaskBasis b{width, height, static_cast<int>(masks.size()), {}};
  b.member.reserve(n * masks.size());
  for (const auto& m : masks) b.member.insert(b.member.end(), m.begin(), m.end());
  return b;
}

MaskBasis masks_from_cells(const std::vector<std::int32_t>& cells, int width, int height,
                           const std::vector<int>& owner, int conditions) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  MaskBasis b{width, height, conditions, std::vector<std::uint8_t>(n * conditions, 0)};
  for (std::size_t p = 0; p < n; ++p) {
    const std::int32_t l = cells[p];
    if (l < 0 || static_cast<std::size_t>(l) >= owner.size() ||
        owner[static_cast<std::size_t>(l)] < 0 || owner[static_cast<std::size_t>(l)] >= conditions)
      fail("lighting_basis: cell {} has no owning condition (lights.json lists {} lights)", l,
           owner.size());
    b.member[static_cast<std::size_t>(owner[static_cast<std::size_t>(l)]) * n + p] = 1;
  }
  return b;
}

std::vector<double> integrate_masks(const Image& envmap, const MaskBasis& basis,
                                    const std::vector<float>& factor) {
  if (envmap.width != basis.width || envmap.height != basis.height)
    fail("lighting_basis: the env map is {}x{}; the masks are {}x{}", envmap.width, envmap.height,
         basis.width, basis.height);
  const auto solid = math::latlong_row_solid_angles(basis.width, basis.height);
  std::vector<double> w(static_cast<std::size_t>(basis.count) * 3, 0.0);
  for (int k = 0; k < basis.count; ++k)
    for (int j = 0; j < basis.height; ++j)
      for (int i = 0; i < basis.width; ++i) {
        if (!basis.in(k, i, j)) continue;
        const double f =
            factor.empty() ? 1.0 : factor[static_cast<std::size_t>(j) * basis.width + i];
        for (int c = 0; c < 3; ++c) {
          const float v = envmap.at(i, j, envmap.channels >= 3 ? c : 0);
          w[static_cast<std::size_t>(k) * 3 + c] += v * f * solid[static_cast<std::size_t>(j)];
        }
      }
  return w;
}

double bright_energy_fraction(const Image& map, double solid_fraction, int measure_width) {
  const bool native =
      measure_width <= 0 || (map.width == measure_width && map.height == measure_width / 2);
  const Image resampled = native || map.empty()
                              ? Image{}
                              : math::resample_latlong(map, measure_width, measure_width / 2);
  const Image& envmap = native || map.empty() ? map : resampled;
  const auto solid = math::latlong_row_solid_angles(envmap.width, envmap.height);
  struct Px {
    double radiance, omega;
  };
  std::vector<Px> px;
  px.reserve(envmap.pixel_count());
  double total = 0.0, sphere = 0.0;
  const int used = std::min(envmap.channels, 3);
  for (int j = 0; j < envmap.height; ++j)
    for (int i = 0; i < envmap.width; ++i) {
      double s = 0.0;
      for (int c = 0; c < used; ++c) s += std::max(0.0f, envmap.at(i, j, c));
      const double om = solid[static_cast<std::size_t>(j)];
      px.push_back({s / used, om});
      total += s / used * om;
      sphere += om;
    }
  if (!(total > 0.0)) return 0.0;
  std::sort(px.begin(), px.end(), [](const Px& a, const Px& b) { return a.radiance > b.radiance; });
  double budget = solid_fraction * sphere, energy = 0.0;
  for (const Px& p : px) {
    if (budget <= 0.0) break;
    const double take = std::min(budget, p.omega);
    energy += p.radiance * take;
    budget -= take;
  }
  return std::min(1.0, energy / total);
}

MaskSetChoice choose_mask_set(const Image& envmap, double threshold) {
  MaskSetChoice c;
  c.measure = bright_energy_fraction(envmap);
  c.threshold = threshold;
  c.chosen = c.measure >= threshold ? "high_freq" : "low_freq";
  c.reason = fmt::format(
      "the brightest 1% of the env map's solid angle holds {:.3f} of its energy (measured at "
      "{}x{}; {} the threshold {:.3f}): {} lighting",
      c.measure, kMaskSetMeasureWidth, kMaskSetMeasureWidth / 2,
      c.measure >= threshold ? "at or above" : "below", threshold,
      c.measure >= threshold ? "high-frequency" : "low-frequency");
  return c;
}

namespace {

std::vector<std::vector<std::uint8_t>> load_masks(const std::vector<std::filesystem::path>& files,
                                                  int width, int height, bool white_is_light) {
  std::vector<std::vector<std::uint8_t>> out;
  for (const auto& f : files)
    out.push_back(mask_membership(io::read_image(f), width, height, white_is_light));
  return out;
}

}  // namespace

namespace {
constexpr SlotDecl kLightingBasisInputs[] = {
    {"envmap", Arity::one, ArtifactType::envmap},
    {"probes", Arity::any, ArtifactType::envmap},
    {"cells", Arity::optional, ArtifactType::cells},
    {"directions", Arity::optional, ArtifactType::directions},
    {"lights", Arity::optional, ArtifactType::table},
    {"masks", Arity::any, ArtifactType::image},
    {"masks_low", Arity::any, ArtifactType::image},
    {"masks_high", Arity::any, ArtifactType::image},
};
constexpr OutputDecl kLightingBasisOutputs[] = {
    {"weights", "weights.rla", ArtifactType::weights},
    {"angles", "weights.json", ArtifactType::angles},
    {"envmap", "envmap.exr", ArtifactType::envmap},
    {"masks", "masks.rla", ArtifactType::masks},
    {"report", "basis.json", ArtifactType::table},
};
constexpr ParamDecl kLightingBasisParams[] = {
    {.name = "conditions",
     .type = ParamType::integer,
     .lo = 1,
     .hi = 100000,
     .doc = "Number of conditions (planner)."},
    {.name = "mask_set",
     .type = ParamType::choice,
     .choices = "given|low_freq|high_freq|auto",
     .doc = "given, or auto between masks_low and masks_high (default when both are given)."},
    {.name = "threshold",
     .type = ParamType::number,
     .default_json = R"(0.5)",
     .lo = 0.0,
     .hi = 1.0,
     .user = true,
     .doc = "Bright-energy fraction at or above which auto picks high_freq."},
    {.name = "white_is_light",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .user = true,
     .doc = "Whether white mask pixels are the light."},
    {.name = "dark_index",
     .type = ParamType::integer,
     .default_json = R"(-1)",
     .lo = -1,
     .hi = 100000,
     .doc = "Index of the dark-room condition, -1 for none (planner)."},
    {.name = "residual",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .user = true,
     .doc = "Give the dark room the residual mask."},
    {.name = "rotations_deg",
     .type = ParamType::array,
     .doc = "Rotations of the env map about +y, degrees (render.rotations)."},
    {.name = "width",
     .type = ParamType::integer,
     .default_json = R"(0)",
     .lo = 0,
     .hi = 1 << 16,
     .doc = "Working resolution width, 0 for the env map's (planner)."},
    {.name = "height",
     .type = ParamType::integer,
     .default_json = R"(0)",
     .lo = 0,
     .hi = 1 << 16,
     .doc = "Working resolution height, 0 for the env map's (planner)."},
    {.name = "mask_of", .type = ParamType::array, .doc = "Condition index of each mask (planner)."},
    {.name = "overlaps",
     .type = ParamType::array,
     .doc = "[k, j] pairs: condition k is the overlap of condition j (planner)."},
    {.name = "integration",
     .type = ParamType::choice,
     .default_json = R"("point")",
     .choices = "point|gaussian_angular|gaussian_pixel",
     .doc = "Cells basis: point (eq. 5.7) or a Gaussian around each cell's light (eq. 5.8), "
            "keeping each cell's energy (planner, from stages.integrate.kind)."},
    {.name = "sigma",
     .type = ParamType::number,
     .default_json = "5",
     .lo = 0.0,
     .hi = 180.0,
     .lo_open = true,
     .doc = "gaussian_angular: width, degrees (planner, from stages.integrate.sigma)."},
    {.name = "variance",
     .type = ParamType::number,
     .default_json = "300",
     .lo = 0.0,
     .hi = 1e12,
     .lo_open = true,
     .doc = "gaussian_pixel: variance, pixels^2 (planner, from stages.integrate.variance)."},
    {.name = "condition_ids",
     .type = ParamType::array,
     .doc = "Condition ids in condition order, for the messages (planner)."},
    {.name = "units",
     .type = ParamType::choice,
     .default_json = R"("probe")",
     .choices = "probe|envmap",
     .user = true,
     .doc = "Weight units: probe (relit frames in the capture's radiance units) or envmap (eq. 5.9 "
            "as written)."},
    {.name = "kind",
     .type = ParamType::choice,
     .choices = "voronoi|masks|mask_sets",
     .user = true,
     .doc = "voronoi, masks or mask_sets (the planner decides from find_lights.method and the "
            "capture).",
     .planner = true},
};
}  // namespace

RELIGHT_STAGE_KIND(lighting_basis) = {"lighting_basis",     7,
                                      kLightingBasisInputs, kLightingBasisOutputs,
                                      kLightingBasisParams, run_lighting_basis};

namespace {

// units probe: each mask's env-map integral is divided by the same mask's integral of the
// condition's own (processed) probe, per channel, so that weight x image is the object under
// the env map's light in that mask, in the capture's radiance units (what ground truth is in).
// Returns the probe energies (condition x channel) and records them in `info`.
std::vector<double> probe_mask_energies(const StageIO& io, const std::vector<Image>& probes,
                                        const MaskBasis& basis, const std::vector<float>& factor,
                                        int conditions, nlohmann::json& info) {
  std::vector<double> probe_energy;
  const auto& pf = io.input_list("probes");
  nlohmann::json unlit = nlohmann::json::array();
  for (int k = 0; k < conditions; ++k) {
    const Image& pr = probes[static_cast<std::size_t>(k)];
    const auto e = integrate_masks(pr, basis, factor);
    double peak = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double v = e[static_cast<std::size_t>(k) * 3 + c];
      if (!std::isfinite(v))
        fail("{}: the probe integrates to a non-finite value over its mask",
             pf[static_cast<std::size_t>(k)].string());
      probe_energy.push_back(v);
      peak = std::max(peak, v);
    }
    if (!(peak > 0.0)) unlit.push_back(k);
  }
  info["units"] = "probe";
  info["probe_energy"] = probe_energy;
  if (static_cast<int>(unlit.size()) == conditions)
    fail(
        "lighting_basis: no condition's probe holds any light inside its mask ({} probes, "
        "first {}): the capture cannot be relit in probe units (check the probes and masks, "
        "or use lighting_basis.units envmap)",
        conditions, pf.front().string());
  if (!unlit.empty()) {
    info["unlit_conditions"] = unlit;
    info["unlit_reason"] =
        "these conditions' probes hold no light inside their masks: weight 0 (their images "
        "cannot be scaled to the env map)";
  }
  return probe_energy;
}

/// The condition ids of param condition_ids (empty when absent).
std::vector<std::string> condition_names(const nlohmann::json& ids) {
  std::vector<std::string> names;
  if (ids.is_array())
    for (const auto& v : ids) names.push_back(v.is_string() ? v.get<std::string>() : v.dump());
  return names;
}

/// The eq. 5.8 kernel of params integration (`integration`), sigma and variance.
IntegrateOptions read_kernel(ParamReader& p, const std::string& integration) {
  IntegrateOptions kernel;
  kernel.kind = integration == "point"            ? IntegrationKind::point
                : integration == "gaussian_pixel" ? IntegrationKind::gaussian_pixel
                                                  : IntegrationKind::gaussian_angular;
  kernel.angular_sigma = p.number("sigma") * math::kPi / 180.0;
  kernel.pixel_variance = p.number("variance");
  return kernel;
}

/// make_disjoint, with a warning per pair that shared pixels (in info["warnings"] and on
/// stderr), naming the conditions by `names`.
void disjoint_with_warnings(std::vector<std::vector<std::uint8_t>>& masks,
                            const std::vector<Image>& probes, int skip,
                            const std::vector<std::string>& names, int w, int h,
                            nlohmann::json& info) {
  auto name = [&](int k) {
    return k < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(k)]
                                               : fmt::format("condition {}", k);
  };
  for (const MaskOverlap& o : make_disjoint(masks, probes, skip)) {
    const std::string text = fmt::format(
        "the masks of conditions '{}' and '{}' overlap in {} pixels of the {}x{} map: each "
        "shared pixel went to one of them ({}), so no light is counted twice",
        name(o.a), name(o.b), o.pixels, w, h,
        probes.empty() ? "the lower condition index" : "the brighter processed probe");
    info["warnings"].push_back(text);
    std::fprintf(stderr, "warning: lighting_basis: %s\n", text.c_str());
  }
}

/// The per-pixel Gaussian of eq. 5.8 on `cells` around each cell's light (input "directions",
/// `lights` of them).
std::vector<float> cell_kernel(const StageIO& io, const CellMap& cells, std::size_t lights,
                               const IntegrateOptions& kernel, const std::string& integration) {
  if (io.input_list("directions").empty())
    fail("lighting_basis: integration '{}' needs the lights' directions (input 'directions')",
         integration);
  const artifacts::LightSet set = artifacts::read_light_set(io.input("directions"));
  if (set.directions.size() != lights)
    fail("lighting_basis: {} lists {} lights; lights.json {}", io.input("directions").string(),
         set.directions.size(), lights);
  return kernel_factors(cells, set, 0.0, kernel);
}

}  // namespace

void run_lighting_basis(const StageIO& io) {
  ParamReader p(relight_stage_kind_lighting_basis, io.params);
  const int conditions = p.integer("conditions");
  const bool two_sets = !io.input_list("masks_low").empty() || !io.input_list("masks_high").empty();
  const std::string mask_set =
      p.has("mask_set") ? p.choice("mask_set") : std::string(two_sets ? "auto" : "given");
  const double threshold = p.number("threshold");
  const bool white_is_light = p.boolean("white_is_light");
  const int dark_index = p.integer("dark_index");
  const bool residual = p.boolean("residual");
  const nlohmann::json& rot = p.raw("rotations_deg");
  const int width = p.integer("width");
  const int height = p.integer("height");
  const nlohmann::json& mask_of = p.raw("mask_of");
  const nlohmann::json& overlaps = p.raw("overlaps");
  const bool probe_units = p.choice("units") == "probe";
  const std::vector<std::string> names = condition_names(p.raw("condition_ids"));
  const std::string integration = p.choice("integration");
  const IntegrateOptions kernel = read_kernel(p, integration);
  p.finish();
  std::vector<double> angles = {0.0};
  if (!rot.is_null()) {
    if (!rot.is_array() || rot.empty())
      fail("lighting_basis: 'rotations_deg' must be a non-empty list of degrees, found {}",
           rot.dump());
    angles = rot.get<std::vector<double>>();
  }
  Image envmap = io::read_envmap(io.input("envmap"));  // linear RGB, negatives -> 0
  if (width > 0 && height > 0 && (envmap.width != width || envmap.height != height))
    envmap = math::resample_latlong(envmap, width, height);
  const int w = envmap.width, h = envmap.height;
  nlohmann::json info;
  // units probe: the conditions' (processed) probes at the map's size, one per condition.
  std::vector<Image> probes;
  if (probe_units) {
    const auto& pf = io.input_list("probes");
    if (pf.size() != static_cast<std::size_t>(conditions))
      fail("lighting_basis: units 'probe' needs one probe per condition ({}), found {}", conditions,
           pf.size());
    for (const auto& f : pf) {
      Image pr = io::read_image(f);
      if (pr.width != w || pr.height != h) pr = math::resample_latlong(pr, w, h);
      probes.push_back(std::move(pr));
    }
  }
  MaskBasis basis;
  std::vector<float> factor;  // per pixel: the kernel of eq. 5.8 (empty: 1, eq. 5.7 and 5.9)
  if (!io.input_list("cells").empty()) {
    const CellMap cells = read_cell_map(io.input("cells"), 1 << 30);
    if (cells.width != w || cells.height != h)
      fail("lighting_basis: cells.rla is {}x{}; the env map is {}x{}", cells.width, cells.height, w,
           h);
    const auto owner = read_light_owners(io.input("lights")).condition;
    basis = masks_from_cells(cells.cell, w, h, owner, conditions);
    info["source"] = "voronoi";
    // Eq. 5.8: the Gaussian integration of each cell around its own light.
    if (kernel.kind != IntegrationKind::point) {
      factor = cell_kernel(io, cells, owner.size(), kernel, integration);
    }
    info["integration"] = integration;
  } else {
    std::string chosen = mask_set;
    if (mask_set == "auto") {
      if (io.input_list("masks_low").empty() || io.input_list("masks_high").empty())
        fail("lighting_basis: mask_set 'auto' needs both a low_freq and a high_freq mask set");
      const MaskSetChoice c = choose_mask_set(envmap, threshold);
      chosen = c.chosen;
      info["auto"] = {{"measure", c.measure}, {"threshold", c.threshold}, {"reason", c.reason}};
    }
    const char* slot = chosen == "given"      ? "masks"
                       : chosen == "low_freq" ? "masks_low"
                                              : "masks_high";
    const auto& files = io.input_list(slot);
    // Mask k of the list belongs to condition mask_of[k]; a condition without a mask (the dark
    // room, whose light comes from everywhere) gets the whole sphere before the residual.
    std::vector<int> owner(files.size());
    for (std::size_t k = 0; k < owner.size(); ++k) owner[k] = static_cast<int>(k);
    if (!mask_of.is_null()) owner = mask_of.get<std::vector<int>>();
    if (owner.size() != files.size())
      fail("lighting_basis: the {} mask set holds {} masks but 'mask_of' names {} conditions",
           chosen, files.size(), owner.size());
    const auto loaded = load_masks(files, w, h, white_is_light);
    std::vector<std::vector<std::uint8_t>> masks(static_cast<std::size_t>(conditions));
    for (std::size_t k = 0; k < owner.size(); ++k) {
      if (owner[k] < 0 || owner[k] >= conditions)
        fail("lighting_basis: 'mask_of' names condition {}; there are {}", owner[k], conditions);
      masks[static_cast<std::size_t>(owner[k])] = loaded[k];
    }
    for (std::size_t c = 0; c < masks.size(); ++c)
      if (masks[c].empty()) {
        if (static_cast<int>(c) != dark_index)
          fail("lighting_basis: condition {} has no mask in the {} mask set", c, chosen);
        masks[c].assign(static_cast<std::size_t>(w) * h, 1);
      }
    // Overlap removal (5.4.3) left condition k with only the part of its light that condition
    // j lacks (full window - half window), so the pixels of both masks go to the one whose
    // probe is brighter there: the masks stay disjoint, no solid angle is counted twice, and a
    // mask drawn wider than its window (low_freq sets) keeps k's light.
    if (!overlaps.is_null()) {
      if (!overlaps.is_array())
        fail("lighting_basis: 'overlaps' must be a list of [k, j] condition pairs, found {}",
             overlaps.dump());
      for (const auto& pair : overlaps) {
        if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_integer() ||
            !pair[1].is_number_integer())
          fail("lighting_basis: 'overlaps' entries must be [k, j] condition indices, found {}",
               pair.dump());
        const int k = pair[0].get<int>(), j = pair[1].get<int>();
        if (k < 0 || j < 0 || k >= conditions || j >= conditions || k == j)
          fail("lighting_basis: 'overlaps' names conditions {} and {}; there are {}", k, j,
               conditions);
        remove_overlap(masks[static_cast<std::size_t>(k)], masks[static_cast<std::size_t>(j)],
                       probe_units ? probes[static_cast<std::size_t>(k)] : Image{},
                       probe_units ? probes[static_cast<std::size_t>(j)] : Image{});
      }
      info["overlaps"] = overlaps;
    }
    // Any other masks that share pixels (drawn by hand, or declared without overlap_of): each
    // shared pixel goes to one condition, the brighter processed probe there (the lowest
    // condition index without probes), so no light is counted twice; each pair is named.
    disjoint_with_warnings(masks, probe_units ? probes : std::vector<Image>{},
                           residual ? dark_index : -1, names, w, h, info);
    basis = make_mask_basis(std::move(masks), w, h, residual ? dark_index : -1);
    info["source"] = "masks";
    info["mask_set"] = chosen;
  }
  std::vector<double> probe_energy;
  if (probe_units)
    probe_energy = probe_mask_energies(io, probes, basis, factor, conditions, info);
  else
    info["units"] = "envmap";
  Weights weights;
  weights.rotations = static_cast<int>(angles.size());
  weights.lights = conditions;
  weights.angles_deg = angles;
  for (std::size_t r = 0; r < angles.size(); ++r) {
    const Image rotated =
        angles[r] == 0.0 ? envmap : math::rotate_latlong_y(envmap, angles[r] * math::kPi / 180.0);
    auto wk = integrate_masks(rotated, basis, factor);
    if (probe_units) {
      for (std::size_t q = 0; q < wk.size(); ++q) {
        // A channel with (almost) no probe light in the mask contributes nothing rather than
        // dividing by ~0; 1e-9 of the condition's brightest channel is the cut-off.
        const std::size_t k = q / 3;
        const double peak =
            std::max({probe_energy[3 * k], probe_energy[3 * k + 1], probe_energy[3 * k + 2]});
        wk[q] = probe_energy[q] > 1e-9 * peak && peak > 0.0 ? wk[q] / probe_energy[q] : 0.0;
      }
    }
    weights.w.insert(weights.w.end(), wk.begin(), wk.end());
    io.report(static_cast<double>(r + 1) / static_cast<double>(angles.size()), "rotation");
  }
  write_weights(io.output_dir, weights);
  io::write_image(io.output("envmap.exr"), envmap);
  write_masks(io.output("masks.rla"), basis);
  std::vector<std::size_t> pixels;
  for (int k = 0; k < basis.count; ++k) pixels.push_back(basis.pixels(k));
  info["pixels"] = pixels;
  write_file_atomic(io.output("basis.json"), info.dump(2) + "\n");
}

}  // namespace relight::stages
