#pragma once
/// Source locations for manifest values, and the list of problems a manifest check collects.
/// Every value decoded from a manifest keeps the place it was written, so that a stage or the
/// executor can say `captures/egg.yaml:14:7: ...` long after the YAML is gone.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace relight::manifest {

/// A place in a manifest file: 1-based line and column (0 when unknown, e.g. a default value).
struct Loc {
  std::string file;  ///< the manifest's path as given by the user
  int line = 0;      ///< 1-based line, 0 when the value was not written (a default)
  int col = 0;       ///< 1-based column

  /// "FILE:LINE:COL" (or just "FILE" when the line is unknown).
  std::string str() const;
  /// True when the value was written in the file (false for defaults).
  bool known() const { return line > 0; }
};

/// A value together with where it was written. A default value has a Loc with line 0.
template <typename T>
struct Located {
  T value{};
  Loc loc;
};

/// One problem found in a manifest: where, and a message with the field path, what was
/// expected and what was found.
struct Problem {
  Loc loc;
  std::string message;

  /// "FILE:LINE:COL: message", the form `validate` prints.
  std::string str() const;
};

/// Problems collected while decoding and checking a manifest (all of them, not just the first).
struct Problems {
  std::vector<Problem> items;
  /// Things that work but are likely not what the user meant (an LDR env map): printed as
  /// "FILE:LINE:COL: warning: message", never a reason to refuse the manifest.
  std::vector<Problem> warnings;

  /// Records a problem.
  void add(const Loc& loc, std::string message) { items.push_back({loc, std::move(message)}); }
  /// Records a warning.
  void warn(const Loc& loc, std::string message) { warnings.push_back({loc, std::move(message)}); }
  bool empty() const { return items.empty(); }
  /// How many problems str() prints before it only counts the rest.
  static constexpr std::size_t kMaxShown = 50;
  /// The problems, one "FILE:LINE:COL: message" per line, in file order: the first kMaxShown,
  /// then a line counting the others (a manifest with 700,000 bad keys printed 700,000 lines).
  std::string str() const;
  /// Sorts by line then column (stable), so the report reads top to bottom.
  void sort();
};

}  // namespace relight::manifest
