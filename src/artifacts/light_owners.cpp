#include "artifacts/light_owners.h"

#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/files.h"

namespace relight::artifacts {

void write_light_owners(const std::filesystem::path& path, const LightOwners& owners) {
  const nlohmann::json table = {{"method", owners.method},
                                {"condition", owners.condition},
                                {"ids", owners.ids},
                                {"share", owners.share}};
  write_file_atomic(path, table.dump(2) + "\n");
}

LightOwners read_light_owners(const std::filesystem::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(path));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not valid JSON: {}", path.string(), e.what());
  }
  if (!j.is_object() || !j.contains("condition") || !j["condition"].is_array())
    fail("{}: expected an object with a 'condition' list (the owning condition of each light)",
         path.string());
  LightOwners o;
  for (std::size_t l = 0; l < j["condition"].size(); ++l) {
    const auto& c = j["condition"][l];
    if (!c.is_number_integer() || c.get<long long>() < 0 || c.get<long long>() > (1 << 30))
      fail("{}: condition[{}] must be a condition index >= 0, found {}", path.string(), l,
           c.dump());
    o.condition.push_back(c.get<int>());
  }
  try {
    o.method = j.value("method", "");
    o.ids = j.value("ids", std::vector<std::string>{});
    o.share = j.value("share", std::vector<double>{});
  } catch (const nlohmann::json::exception& e) {
    fail("{}: expected 'method' text, 'ids' a list of text and 'share' a list of numbers: {}",
         path.string(), e.what());
  }
  return o;
}

}  // namespace relight::artifacts
