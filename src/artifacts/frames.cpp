#include "artifacts/frames.h"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/files.h"

namespace relight::artifacts {

std::string frame_file_name(int k, const std::string& extension) {
  return fmt::format("{:04d}{}", k, extension);
}

FrameSet read_frame_set(const std::filesystem::path& dir) {
  const auto index = dir / kFrameIndexFile;
  FrameSet fs;
  try {
    fs.angles_deg =
        nlohmann::json::parse(read_file_text(index)).at("angles_deg").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    fail("{}: expected {{\"angles_deg\": [...]}}: {}", index.string(), e.what());
  }
  if (fs.angles_deg.empty()) fail("{}: no frames", index.string());
  for (std::size_t k = 0; k < fs.angles_deg.size(); ++k) {
    auto f = dir / frame_file_name(static_cast<int>(k), ".exr");
    if (!std::filesystem::exists(f))
      fail("{}: frame {} of {} is missing", f.string(), k, fs.angles_deg.size());
    fs.files.push_back(f);
  }
  return fs;
}

void write_frame_set_index(const std::filesystem::path& dir, const std::vector<double>& angles_deg,
                           const std::vector<double>& scale) {
  assert(scale.empty() || scale.size() == angles_deg.size());
  nlohmann::json j;
  j["angles_deg"] = angles_deg;
  if (!scale.empty()) j["scale"] = scale;
  write_file_atomic(dir / kFrameIndexFile, j.dump(1));
}

std::vector<double> read_frame_scales(const std::filesystem::path& dir, std::size_t count) {
  const auto index = dir / kFrameIndexFile;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(index));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not JSON: {}", index.string(), e.what());
  }
  std::vector<double> scale(count, 1.0);
  if (!j.is_object() || !j.contains("scale")) return scale;
  const auto& s = j["scale"];
  if (!s.is_array() || s.size() != count)
    fail("{}: 'scale' must be a list of {} numbers (one per frame), found {}", index.string(),
         count, s.dump().substr(0, 80));
  for (std::size_t k = 0; k < count; ++k) {
    if (!s[k].is_number() || !std::isfinite(s[k].get<double>()) || s[k].get<double>() <= 0)
      fail("{}: scale of frame {} must be a finite positive number, found {}", index.string(), k,
           s[k].dump());
    scale[k] = s[k].get<double>();
  }
  return scale;
}

}  // namespace relight::artifacts
