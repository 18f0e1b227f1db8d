#include "stages/params.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "base/strings.h"

namespace relight::stages {

ParamReader::ParamReader(std::string stage, const nlohmann::json& params)
    : stage_(std::move(stage)), params_(params) {
  if (!params_.is_null() && !params_.is_object())
    fail("{}: params must be a mapping, found {}", stage_, params_.type_name());
}

bool ParamReader::has(const std::string& key) const {
  return params_.is_object() && params_.contains(key);
}

const nlohmann::json& ParamReader::raw(const std::string& key) {
  static const nlohmann::json null_value;  // immutable sentinel, not shared state
  read_.insert(key);
  if (!has(key)) return null_value;
  return params_.at(key);
}

double ParamReader::number(const std::string& key, double fallback) {
  const auto& v = raw(key);
  if (v.is_null()) return fallback;
  if (!v.is_number()) fail("{}: '{}' must be a number, found {}", stage_, key, v.dump());
  double d = v.get<double>();
  if (!std::isfinite(d)) fail("{}: '{}' must be finite, found {}", stage_, key, v.dump());
  return d;
}

double ParamReader::number_in(const std::string& key, double fallback, double lo, double hi) {
  double d = number(key, fallback);
  if (d < lo || d > hi) fail("{}: '{}' must be in [{}, {}], found {}", stage_, key, lo, hi, d);
  return d;
}

int ParamReader::integer_in(const std::string& key, int fallback, int lo, int hi) {
  const auto& v = raw(key);
  if (v.is_null()) return fallback;
  if (!v.is_number_integer()) fail("{}: '{}' must be an integer, found {}", stage_, key, v.dump());
  auto i = v.get<long long>();
  if (i < lo || i > hi) fail("{}: '{}' must be in [{}, {}], found {}", stage_, key, lo, hi, i);
  return static_cast<int>(i);
}

bool ParamReader::boolean(const std::string& key, bool fallback) {
  const auto& v = raw(key);
  if (v.is_null()) return fallback;
  if (!v.is_boolean()) fail("{}: '{}' must be true or false, found {}", stage_, key, v.dump());
  return v.get<bool>();
}

std::string ParamReader::text(const std::string& key, const std::string& fallback) {
  const auto& v = raw(key);
  if (v.is_null()) return fallback;
  if (!v.is_string()) fail("{}: '{}' must be a string, found {}", stage_, key, v.dump());
  return v.get<std::string>();
}

std::string ParamReader::choice(const std::string& key, const std::string& fallback,
                                const std::vector<std::string>& choices) {
  std::string s = text(key, fallback);
  if (std::find(choices.begin(), choices.end(), s) == choices.end()) {
    std::string hint = did_you_mean(s, choices);
    fail("{}: '{}' must be one of {}, found '{}'{}", stage_, key, join(choices, ", "), s, hint);
  }
  return s;
}

void ParamReader::finish() const {
  if (!params_.is_object()) return;
  std::vector<std::string> known(read_.begin(), read_.end());
  for (const auto& [key, value] : params_.items()) {
    if (!read_.count(key))
      fail("{}: unknown parameter '{}'{}", stage_, key, did_you_mean(key, known));
  }
}

}  // namespace relight::stages
