#include "manifest/todo.h"

#include <fmt/format.h>

#include <fstream>
#include <string>
#include <vector>

namespace relight::manifest::detail {

namespace {

/// The comment after '#' on 1-based line `line` of `lines` (a '#' outside quotes), or "".
std::string comment_of(const std::vector<std::string>& lines, int line) {
  if (line < 1 || static_cast<std::size_t>(line) > lines.size()) return {};
  const std::string& s = lines[static_cast<std::size_t>(line - 1)];
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '#' && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t')) {
      std::string t = s.substr(i + 1);
      const auto b = t.find_first_not_of(' ');
      return b == std::string::npos ? std::string() : t.substr(b);
    }
  }
  return {};
}

void walk(const YAML::Node& n, const std::string& field, const std::vector<std::string>& lines,
          Reader& r, std::size_t& count) {
  if (n.IsMap()) {
    for (const auto& kv : n) walk(kv.second, field_key(field, kv.first.Scalar()), lines, r, count);
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) walk(n[i], field_index(field, i), lines, r, count);
  } else if (n.IsScalar() && n.Tag() == "?" && n.Scalar() == kTodo) {
    const std::string c = comment_of(lines, r.loc(n).line);
    r.problem(n, field.empty() ? "value" : field,
              "still TODO (left by `relight-pipeline init`)" +
                  (c.empty() ? std::string(": replace it with the value") : ": " + c));
    ++count;
  }
}

}  // namespace

std::size_t report_todos(const YAML::Node& root, const std::filesystem::path& file, Reader& r) {
  std::vector<std::string> lines;
  std::ifstream in(file);
  for (std::string s; std::getline(in, s);) lines.push_back(s);
  std::size_t count = 0;
  walk(root, "", lines, r, count);
  return count;
}

}  // namespace relight::manifest::detail
