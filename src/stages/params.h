#pragma once
/// Reading a stage's params through its kind's declaration (stages/stage.h): defaults,
/// ranges and choices come from the ParamDecl, and any key the node was given that the run
/// function never read is an error (a typo in a pipeline must not be silently ignored;
/// pbrt's ReportUnused), with a `did you mean` hint among the declared names.
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>

#include "stages/stage.h"

namespace relight::stages {

/// The parsed default of `decl` (null when it declares none).
nlohmann::json param_default(const ParamDecl& decl);

class ParamReader {
 public:
  /// Messages name the kind ("integrate: 'sigma' must be in (0, 180], found -1").
  ParamReader(const StageKind& kind, const nlohmann::json& params);
  /// The reader keeps a reference to `params`: a temporary would dangle.
  ParamReader(const StageKind& kind, nlohmann::json&& params) = delete;
  /// A reader without a declaration, for exposure_scale.cpp only (a kind that is not in the
  /// table and is being removed): number(key, fallback) and finish().
  ParamReader(std::string kind_name, const nlohmann::json& params);
  double number(std::string_view key, double fallback);

  /// A number in the declared range: the given value, else the declared default. Throws
  /// UserError naming the kind and key when it is not a finite number, out of range, or
  /// absent without a default.
  double number(std::string_view key);
  int integer(std::string_view key);
  bool boolean(std::string_view key);
  std::string text(std::string_view key);
  /// A string that must be one of the declared choices.
  std::string choice(std::string_view key);
  /// The raw value: the given one, else the declared default, else null; marked as read.
  const nlohmann::json& raw(std::string_view key);
  /// Whether the node was given `key` (defaults do not count).
  bool has(std::string_view key) const;
  /// Throws UserError for the first key the node was given that is not a declared param
  /// (with `did you mean`), is read by the planner only, or was never read.
  void finish() const;

 private:
  /// The declaration of `key`; a key the kind does not declare is a bug of the stage.
  const ParamDecl& decl(std::string_view key, ParamType type) const;
  const nlohmann::json& value(const ParamDecl& d);

  static const StageKind kUndeclared;
  const StageKind& kind_;
  std::string name_;  ///< the kind's name in messages
  const nlohmann::json& params_;
  std::set<std::string, std::less<>> read_;
  std::map<std::string, nlohmann::json, std::less<>> defaults_;
};

}  // namespace relight::stages
