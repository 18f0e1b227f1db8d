#include "manifest/located.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace relight::manifest {

std::string Loc::str() const {
  if (line <= 0) return file;
  return fmt::format("{}:{}:{}", file, line, col);
}

std::string Problem::str() const { return fmt::format("{}: {}", loc.str(), message); }

std::string Problems::str() const {
  std::string out;
  for (std::size_t i = 0; i < items.size() && i < kMaxShown; ++i) {
    if (!out.empty()) out += '\n';
    out += items[i].str();
  }
  if (items.size() > kMaxShown)
    out += fmt::format("\n... and {} more problems ({} in all; the first {} are shown)",
                       items.size() - kMaxShown, items.size(), kMaxShown);
  return out;
}

void Problems::sort() {
  // Files keep the order they first appear in; within a file, top to bottom.
  std::map<std::string, std::size_t> order;
  for (const auto& p : items) order.emplace(p.loc.file, order.size());
  std::stable_sort(items.begin(), items.end(), [&](const Problem& a, const Problem& b) {
    std::size_t fa = order.at(a.loc.file), fb = order.at(b.loc.file);
    if (fa != fb) return fa < fb;
    if (a.loc.line != b.loc.line) return a.loc.line < b.loc.line;
    return a.loc.col < b.loc.col;
  });
}

}  // namespace relight::manifest
