#include "edit/yaml_tree.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstddef>
#include <sstream>
#include <vector>

#include "base/error.h"

namespace relight::edit {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kMaxDepth = 64;  // the manifest loader's nesting cap

YAML::Node parse(const std::string& text, const fs::path& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail("{}:{}:{}: not YAML: {}", file.string(), e.mark.line + 1, e.mark.column + 1, e.msg);
  }
}

json scalar(const YAML::Node& node) {
  if (node.IsNull()) return json{{"n", true}};
  // yaml-cpp tags a plain scalar "?" and a quoted, literal or folded one "!" (an explicit tag
  // such as !!str is kept as quoted: the text then reads back as a string).
  const bool plain = node.Tag() == "?";
  return json{{plain ? "p" : "q", node.Scalar()}};
}

// Depth-limited: a validated manifest nests at most kMaxDepth levels, so the recursion is
// bounded whatever the input.
json tree(const YAML::Node& node, int depth, const fs::path& file) {
  if (depth > kMaxDepth)
    fail("{}:{}:{}: nested deeper than {} levels", file.string(), node.Mark().line + 1,
         node.Mark().column + 1, kMaxDepth);
  if (node.IsSequence()) {
    json out = json::array();
    for (const auto& item : node) out.push_back(tree(item, depth + 1, file));
    return out;
  }
  if (node.IsMap()) {
    json entries = json::array();
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        fail("{}:{}:{}: expected a plain key, found a {}", file.string(), kv.first.Mark().line + 1,
             kv.first.Mark().column + 1, kv.first.IsMap() ? "mapping" : "sequence");
      entries.push_back(json::array({scalar(kv.first), tree(kv.second, depth + 1, file)}));
    }
    return json{{"m", entries}};
  }
  return scalar(node);
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    const std::size_t end = nl == std::string::npos ? text.size() : nl + 1;
    lines.push_back(text.substr(start, end - start));
    start = end;
  }
  return lines;
}

bool blank_or_comment(const std::string& line) {
  const std::size_t first = line.find_first_not_of(" \t\r\n");
  return first == std::string::npos || line[first] == '#';
}

}  // namespace

json yaml_tree(const std::string& text, const fs::path& file) {
  return tree(parse(text, file), 0, file);
}

json yaml_sections(const std::string& text, const fs::path& file) {
  const YAML::Node root = parse(text, file);
  const json whole = json::array({json{{"section", "*"}}});
  if (!root.IsMap() || root.Style() == YAML::EmitterStyle::Flow) return whole;
  struct Key {
    std::string name;
    int line;
  };
  std::vector<Key> keys;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar() || kv.first.Mark().column != 0) return whole;
    keys.push_back({kv.first.Scalar(), kv.first.Mark().line});
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.line < b.line; });
  const std::vector<std::string> lines = split_lines(text);
  const int n = static_cast<int>(lines.size());
  // Line ranges [begin, end) of the two sections, in file order.
  struct Range {
    std::string name;
    int begin, end;
  };
  std::vector<Range> ranges;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (keys[k].name != "conditions" && keys[k].name != "mask_sets") continue;
    int end = k + 1 < keys.size() ? keys[k + 1].line : n;
    while (end > keys[k].line + 1 && blank_or_comment(lines[static_cast<std::size_t>(end - 1)]))
      --end;
    ranges.push_back({keys[k].name, keys[k].line, end});
  }
  json out = json::array();
  std::string pending;
  int at = 0;
  auto take = [&](int upto) {
    for (; at < upto; ++at) pending += lines[static_cast<std::size_t>(at)];
  };
  bool has_masks = false;
  for (const Range& r : ranges) {
    take(r.begin);
    if (!pending.empty()) out.push_back(json{{"text", pending}});
    pending.clear();
    out.push_back(json{{"section", r.name}});
    at = r.end;
    has_masks = has_masks || r.name == "mask_sets";
  }
  take(n);
  if (!pending.empty() && pending.back() != '\n') pending += '\n';
  if (!pending.empty()) out.push_back(json{{"text", pending}});
  if (!has_masks) out.push_back(json{{"section", "mask_sets"}});
  return out;
}

}  // namespace relight::edit
