#include "artifacts/weights.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "artifacts/near_geometry_json.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"

namespace relight::artifacts {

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
  nlohmann::json j;
  j["angles_deg"] = weights.angles_deg;
  if (weights.anchors) {
    const WeightAnchors& a = *weights.anchors;
    for (double x : a.w) {
      v.push_back(static_cast<float>(x));
      if (!std::isfinite(v.back()))
        fail("{}: an anchor weight is not finite ({})", (dir / "weights.rla").string(), x);
    }
    h.shape.insert(h.shape.begin(), static_cast<std::uint64_t>(1 + a.count()));
    j["near"] = {{"grid", {a.grid_x, a.grid_y}},
                 {"x", {a.x0, a.x1}},
                 {"y", {a.y0, a.y1}},
                 {"geometry", near_geometry_to_json(a.geometry)}};
  }
  io::write_array(dir / "weights.rla", h, v.data());
  write_file_atomic(dir / "weights.json", j.dump(1));
}

Weights read_weights(const std::filesystem::path& rla, const std::filesystem::path& json) {
  io::MappedArray a(rla);
  const auto& shape = a.shape();
  const bool near = shape.size() == 4;
  if (a.dtype() != io::DType::f32 || (shape.size() != 3 && !near) || shape.back() != 3 ||
      (near && shape[0] < 2))
    fail("{}: expected an f32 array [rotations, lights, 3] (or [1 + anchors, rotations, lights, "
         "3] for near lights)",
         rla.string());
  Weights wt;
  const std::size_t o = near ? 1 : 0;
  wt.rotations = static_cast<int>(shape[o]);
  wt.lights = static_cast<int>(shape[o + 1]);
  const std::size_t slab = static_cast<std::size_t>(wt.rotations) * wt.lights * 3;
  for (std::size_t q = 0; q < a.element_count(); ++q)
    if (!std::isfinite(a.f32()[q]))
      fail("{}: weight {} is not finite ({})", rla.string(), q, a.f32()[q]);
  wt.w.assign(a.f32(), a.f32() + slab);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(json));
    wt.angles_deg = j.at("angles_deg").get<std::vector<double>>();
    if (near != j.contains("near"))
      fail("{}: {} 'near' for the {}-dimensional {}", json.string(), near ? "no" : "a",
           shape.size(), rla.string());
    if (near) {
      const nlohmann::json& n = j.at("near");
      WeightAnchors an;
      an.grid_x = n.at("grid").at(0).get<int>();
      an.grid_y = n.at("grid").at(1).get<int>();
      an.x0 = n.at("x").at(0).get<double>();
      an.x1 = n.at("x").at(1).get<double>();
      an.y0 = n.at("y").at(0).get<double>();
      an.y1 = n.at("y").at(1).get<double>();
      an.geometry = near_geometry_from_json(n.at("geometry"), json.string(), "near.geometry");
      if (an.grid_x < 2 || an.grid_y < 2 || static_cast<std::size_t>(an.count()) + 1 != shape[0])
        fail("{}: near.grid {}x{} does not match the {} anchor slabs of {}", json.string(),
             an.grid_x, an.grid_y, shape[0] - 1, rla.string());
      an.w.assign(a.f32() + slab, a.f32() + a.element_count());
      wt.anchors = std::move(an);
    }
  } catch (const nlohmann::json::exception& e) {
    fail("{}: expected {{\"angles_deg\": [...]}}: {}", json.string(), e.what());
  }
  if (static_cast<int>(wt.angles_deg.size()) != wt.rotations)
    fail("{}: {} angles for {} rotations in {}", json.string(), wt.angles_deg.size(), wt.rotations,
         rla.string());
  return wt;
}

}  // namespace relight::artifacts
