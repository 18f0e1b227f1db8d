#include "artifacts/weights.h"

#include <cmath>
#include <nlohmann/json.hpp>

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
  for (std::size_t q = 0; q < wt.w.size(); ++q)
    if (!std::isfinite(wt.w[q])) fail("{}: weight {} is not finite ({})", rla.string(), q, wt.w[q]);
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

}  // namespace relight::artifacts
