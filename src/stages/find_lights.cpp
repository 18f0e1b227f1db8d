#include "stages/find_lights.h"

#include <cmath>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/kmeans_sphere.h"
#include "math/latlong.h"
#include "math/sampling.h"
#include "stages/light_directions.h"
#include "stages/params.h"

namespace relight::stages {

namespace {

double pixel_energy(const Image& map, int i, int j, double solid) {
  const int used = std::min(map.channels, 3);
  double s = 0.0;
  const float* px = map.pixel(i, j);
  for (int c = 0; c < used; ++c)
    if (std::isfinite(px[c]) && px[c] > 0.0f) s += px[c];
  return s / used * solid;
}

}  // namespace

std::vector<math::Vec3> manual_light_directions(const std::vector<ManualLight>& lights, int width,
                                                int height) {
  std::vector<math::Vec3> out;
  for (std::size_t k = 0; k < lights.size(); ++k) {
    const ManualLight& l = lights[k];
    switch (l.kind) {
      case ManualLight::Kind::direction:
        out.push_back(math::direction_from_angles(l.theta, l.phi));
        break;
      case ManualLight::Kind::pixel:
        if (!(l.x >= 0 && l.x < width && l.y >= 0 && l.y < height))
          fail("find_lights: light {} is pixel ({}, {}), outside the {}x{} probe", k, l.x, l.y,
               width, height);
        out.push_back(math::latlong_pixel_direction(static_cast<int>(l.x), static_cast<int>(l.y),
                                                    width, height));
        break;
      case ManualLight::Kind::rect:
        if (!(l.w > 0 && l.h > 0 && l.x >= 0 && l.y >= 0 && l.x + l.w <= width &&
              l.y + l.h <= height))
          fail(
              "find_lights: light {} is rectangle [{}, {}, {}, {}], not a non-empty rectangle "
              "inside the {}x{} probe",
              k, l.x, l.y, l.w, l.h, width, height);
        out.push_back(
            math::direction_from_latlong_coord({l.x + 0.5 * l.w, l.y + 0.5 * l.h}, width, height));
        break;
    }
  }
  return out;
}

SampledLights importance_lights(const Image& map, int samples, int clusters, std::uint64_t seed) {
  SampledLights out;
  const auto pts = math::importance_sample_directions(map, samples, seed);
  if (pts.empty()) return out;
  const math::SphereClusters cl = math::kmeans_sphere(pts, {}, clusters, seed);
  out.directions = cl.centres;
  for (double w : cl.weights) out.energy_share.push_back(w / static_cast<double>(pts.size()));
  return out;
}

std::optional<math::Vec3> energy_median_direction(const Image& map) {
  const auto solid = math::latlong_row_solid_angles(map.width, map.height);
  double total = 0.0;
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i)
      total += pixel_energy(map, i, j, solid[static_cast<std::size_t>(j)]);
  if (!(total > 0.0)) return std::nullopt;
  double run = 0.0;
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i) {
      run += pixel_energy(map, i, j, solid[static_cast<std::size_t>(j)]) / total;
      // "reaches 0.5 or slightly above": a tolerance keeps an exact half from rounding past.
      if (run >= 0.5 - 1e-12) return math::latlong_pixel_direction(i, j, map.width, map.height);
    }
  // Rounding left the sum a hair below 0.5: the last pixel with energy is the median.
  for (int j = map.height; j-- > 0;)
    for (int i = map.width; i-- > 0;)
      if (pixel_energy(map, i, j, 1.0) > 0.0)
        return math::latlong_pixel_direction(i, j, map.width, map.height);
  return std::nullopt;
}

std::optional<math::Vec3> energy_centroid_direction(const Image& map) {
  const auto solid = math::latlong_row_solid_angles(map.width, map.height);
  math::Vec3 sum;
  double total = 0.0;
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i) {
      const double e = pixel_energy(map, i, j, solid[static_cast<std::size_t>(j)]);
      if (e <= 0.0) continue;
      total += e;
      sum = sum + e * math::latlong_pixel_direction(i, j, map.width, map.height);
    }
  if (!(total > 0.0) || !(math::length(sum) > 1e-9 * total)) return std::nullopt;
  return math::normalize(sum);
}

namespace {

std::vector<ManualLight> parse_manual(const nlohmann::json& lights, const std::string& id) {
  std::vector<ManualLight> out;
  if (!lights.is_array())
    fail("find_lights: condition '{}': 'lights' must be a list, found {}", id, lights.dump());
  for (const auto& l : lights) {
    ManualLight m;
    auto nums = [&](const char* key, std::size_t n) {
      const auto& v = l.at(key);
      if (!v.is_array() || v.size() != n)
        fail("find_lights: condition '{}': '{}' must hold {} numbers, found {}", id, key, n,
             v.dump());
      std::vector<double> r;
      for (const auto& x : v) r.push_back(x.get<double>());
      return r;
    };
    if (l.is_object() && l.contains("pixel")) {
      const auto v = nums("pixel", 2);
      m.kind = ManualLight::Kind::pixel;
      m.x = v[0];
      m.y = v[1];
    } else if (l.is_object() && l.contains("rect")) {
      const auto v = nums("rect", 4);
      m.kind = ManualLight::Kind::rect;
      m.x = v[0];
      m.y = v[1];
      m.w = v[2];
      m.h = v[3];
    } else if (l.is_object() && l.contains("theta") && l.contains("phi")) {
      m.theta = l.at("theta").get<double>();
      m.phi = l.at("phi").get<double>();
    } else {
      fail(
          "find_lights: condition '{}': a light must be {{theta, phi}}, {{pixel}} or {{rect}}, "
          "found {}",
          id, l.dump());
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace

void run_find_lights(const StageIO& io) {
  ParamReader p("find_lights", io.params);
  const std::string method =
      p.choice("method", "centroid", {"manual", "importance", "median", "centroid"});
  const int samples = p.integer_in("samples", 4096, 1, 1 << 24);
  const int default_clusters = p.integer_in("clusters", 1, 1, 1000);
  const auto seed = static_cast<std::uint64_t>(p.integer_in("seed", 1, 0, 2147483647));
  const nlohmann::json conditions = p.raw("conditions");
  p.finish();
  const auto& probes = io.input_list("probes");
  if (!conditions.is_array() || conditions.size() != probes.size())
    fail("find_lights: 'conditions' must list one entry per probe ({} probes), found {}",
         probes.size(), conditions.dump());
  LightSet set;
  nlohmann::json owner = nlohmann::json::array(), ids = nlohmann::json::array(),
                 shares = nlohmann::json::array();
  for (std::size_t k = 0; k < probes.size(); ++k) {
    const Image map = io::read_image(probes[k]);
    const auto& cond = conditions[k];
    const std::string id = cond.value("id", std::to_string(k));
    ids.push_back(id);
    std::vector<math::Vec3> dirs;
    std::vector<double> share;
    if (method == "manual") {
      dirs = manual_light_directions(
          parse_manual(cond.value("lights", nlohmann::json::array()), id), map.width, map.height);
      if (dirs.empty())
        fail(
            "find_lights: condition '{}' lists no manual light; method 'manual' needs at least "
            "one point or rectangle",
            id);
    } else {
      std::optional<math::Vec3> d;
      if (method == "importance") {
        const auto s =
            importance_lights(map, samples, cond.value("clusters", default_clusters), seed);
        dirs = s.directions;
        share = s.energy_share;
      } else {
        d = method == "median" ? energy_median_direction(map) : energy_centroid_direction(map);
        if (d) dirs.push_back(*d);
      }
      if (dirs.empty())
        fail(
            "find_lights: condition '{}': its probe {} holds no usable energy, so no light "
            "direction can be found ({})",
            id, probes[k].string(), method);
    }
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      set.directions.push_back(dirs[i]);
      set.intensities.push_back({1.0, 1.0, 1.0});
      owner.push_back(k);
      shares.push_back(i < share.size() ? share[i] : 1.0);
    }
    io.report(static_cast<double>(k + 1) / static_cast<double>(probes.size()), id);
  }
  write_file_atomic(io.output("directions.json"), light_set_to_json(set).dump(2) + "\n");
  const nlohmann::json table = {
      {"method", method}, {"condition", owner}, {"ids", ids}, {"share", shares}};
  write_file_atomic(io.output("lights.json"), table.dump(2) + "\n");
}

namespace {
constexpr SlotDecl kFindLightsInputs[] = {
    {"probes", Arity::many, ArtifactType::envmap},
};
constexpr OutputDecl kFindLightsOutputs[] = {
    {"directions", "directions.json", ArtifactType::directions},
    {"lights", "lights.json", ArtifactType::table},
};
constexpr ParamDecl kFindLightsParams[] = {
    {.name = "method",
     .type = ParamType::choice,
     .default_json = R"("centroid")",
     .choices = "manual|importance|median|centroid",
     .doc = "How each probe's lights are found."},
    {.name = "samples",
     .type = ParamType::integer,
     .default_json = R"(4096)",
     .lo = 1,
     .hi = 1 << 24,
     .user = true,
     .doc = "Importance samples drawn per condition."},
    {.name = "clusters",
     .type = ParamType::integer,
     .default_json = R"(1)",
     .lo = 1,
     .hi = 1000,
     .user = true,
     .doc = "k of the k-means on the sphere."},
    {.name = "seed",
     .type = ParamType::integer,
     .default_json = R"(1)",
     .lo = 0,
     .hi = 2147483647,
     .doc = "Seed of the importance sampler and k-means."},
    {.name = "conditions",
     .type = ParamType::array,
     .doc = "Per condition: its id and manual lights (planner)."},
};
}  // namespace

RELIGHT_STAGE_KIND(find_lights) = {
    "find_lights", 1, kFindLightsInputs, kFindLightsOutputs, kFindLightsParams, run_find_lights};

}  // namespace relight::stages
