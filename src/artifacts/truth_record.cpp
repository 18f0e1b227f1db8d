#include "artifacts/truth_record.h"

#include <cmath>

#include "base/error.h"
#include "base/files.h"

namespace relight::artifacts {
namespace {

/// Throws UserError naming `path` unless `s` is finite and > 0.
void check_scale(const std::filesystem::path& path, double s) {
  if (!std::isfinite(s) || s <= 0)
    fail("{}: linear_scale must be a positive finite number, found {}", path.string(), s);
}

}  // namespace

void write_truth_record(const std::filesystem::path& path, const nlohmann::ordered_json& record) {
  if (record.is_object() && record.contains("linear_scale")) {
    if (!record["linear_scale"].is_number())
      fail("{}: linear_scale must be a number, found {}", path.string(),
           record["linear_scale"].dump());
    check_scale(path, record["linear_scale"].get<double>());
  }
  write_file_atomic(path, record.dump(2) + "\n");
}

double read_linear_scale(const std::filesystem::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(path));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: expected JSON with a number linear_scale, found a parse error: {}", path.string(),
         e.what());
  }
  if (!j.is_object() || !j.contains("linear_scale") || !j["linear_scale"].is_number())
    fail("{}: expected a number field linear_scale (radiance -> linear image units), found {}",
         path.string(),
         j.is_object() && j.contains("linear_scale") ? j["linear_scale"].dump()
                                                     : std::string("none"));
  const double s = j["linear_scale"].get<double>();
  check_scale(path, s);
  return s;
}

}  // namespace relight::artifacts
