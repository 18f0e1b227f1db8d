#include "manifest/overrides.h"

#include <vector>

#include "base/error.h"
#include "base/strings.h"

namespace relight::manifest {
namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace

std::pair<std::string, std::string> split_override(const std::string& text) {
  auto eq = text.find('=');
  if (eq == std::string::npos) fail("--set {}: expected key.path=value, found no '='", text);
  std::string key = text.substr(0, eq);
  if (key.empty()) fail("--set {}: expected key.path=value, found an empty key", text);
  return {key, text.substr(eq + 1)};
}

YAML::Node apply_override(YAML::Node& root, const std::string& key_path, const std::string& value) {
  std::vector<std::string> parts = split_path(key_path);
  for (const auto& p : parts)
    if (p.empty()) fail("--set {}={}: expected key.path with no empty part", key_path, value);
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    fail("--set {}={}: the value is not valid YAML: {}", key_path, value, e.msg);
  }
  // Walk with fresh handles: YAML::Node assignment would rebind, not copy, the tree.
  std::vector<YAML::Node> chain{root};
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& key = parts[i];
    YAML::Node cur = chain.back();
    bool last = i + 1 == parts.size();
    std::string where = walked.empty() ? "the top level" : "'" + walked + "'";
    if (cur.IsSequence()) {
      if (!all_digits(key) || std::stoul(key) >= cur.size())
        fail("--set {}={}: {} is a list of {} entries, found index '{}'", key_path, value, where,
             cur.size(), key);
      std::size_t index = std::stoul(key);
      if (last) {
        cur[index] = parsed;
        return cur[index];
      }
      chain.push_back(cur[index]);
    } else if (cur.IsMap() || cur.IsNull()) {
      std::vector<std::string> keys;
      bool found = false;
      for (auto it = cur.begin(); cur.IsMap() && it != cur.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        keys.push_back(it->first.Scalar());
        found = found || it->first.Scalar() == key;
      }
      if (last) {
        cur[key] = parsed;
        return cur[key];
      }
      if (!found)
        fail("--set {}={}: no key '{}' under {}{}", key_path, value, key, where,
             did_you_mean(key, keys));
      chain.push_back(cur[key]);
    } else {
      fail("--set {}={}: {} is not a mapping or list, so it has no key '{}'", key_path, value,
           where, key);
    }
    walked += (walked.empty() ? "" : ".") + key;
  }
  return parsed;  // unreachable: the loop returns at the last part
}

}  // namespace relight::manifest
