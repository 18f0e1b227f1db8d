#pragma once
/// Reading a stage's params from JSON with defaults, range checks, and an error for any key
/// nobody read (a typo in a pipeline must not be silently ignored; pbrt's ReportUnused).
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace relight::stages {

class ParamReader {
 public:
  /// `stage` names the stage kind in messages ("integrate: 'sigma' must be > 0, found -1").
  ParamReader(std::string stage, const nlohmann::json& params);

  double number(const std::string& key, double fallback);
  /// A number checked to lie in [lo, hi]; throws UserError naming the stage and key.
  double number_in(const std::string& key, double fallback, double lo, double hi);
  int integer_in(const std::string& key, int fallback, int lo, int hi);
  bool boolean(const std::string& key, bool fallback);
  std::string text(const std::string& key, const std::string& fallback);
  /// A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& choices);
  /// The raw value (null when absent), marked as read.
  const nlohmann::json& raw(const std::string& key);
  bool has(const std::string& key) const;
  /// Throws UserError listing every key that was never read, with `did you mean` hints.
  void finish() const;

 private:
  std::string stage_;
  const nlohmann::json& params_;
  std::set<std::string> read_;
};

}  // namespace relight::stages
