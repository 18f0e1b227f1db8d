#include "stages/params.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "base/error.h"
#include "base/strings.h"

namespace relight::stages {

namespace {

std::vector<std::string> split_choices(std::string_view s) {
  std::vector<std::string> out;
  while (!s.empty()) {
    const auto bar = s.find('|');
    out.emplace_back(s.substr(0, bar));
    if (bar == std::string_view::npos) break;
    s.remove_prefix(bar + 1);
  }
  return out;
}

std::string range_text(const ParamDecl& d) {
  return fmt::format("{}{}, {}{}", d.lo_open ? '(' : '[', d.lo, d.hi, d.hi_open ? ')' : ']');
}

bool in_range(const ParamDecl& d, double v) {
  return (d.lo_open ? v > d.lo : v >= d.lo) && (d.hi_open ? v < d.hi : v <= d.hi);
}

}  // namespace

nlohmann::json param_default(const ParamDecl& decl) {
  if (decl.default_json.empty()) return nullptr;
  return nlohmann::json::parse(decl.default_json);
}

const StageKind ParamReader::kUndeclared = {"", 0, {}, {}, {}, nullptr};

ParamReader::ParamReader(std::string kind_name, const nlohmann::json& params)
    : ParamReader(kUndeclared, params) {
  name_ = std::move(kind_name);
}

double ParamReader::number(std::string_view key, double fallback) {
  read_.emplace(key);
  if (!has(key)) return fallback;
  const auto& v = params_.find(std::string(key)).value();
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    fail("{}: '{}' must be a finite number, found {}", name_, key, v.dump());
  return v.get<double>();
}

ParamReader::ParamReader(const StageKind& kind, const nlohmann::json& params)
    : kind_(kind), name_(kind.name), params_(params) {
  if (!params_.is_null() && !params_.is_object())
    fail("{}: params must be a mapping, found {}", name_, params_.type_name());
}

bool ParamReader::has(std::string_view key) const {
  return params_.is_object() && params_.contains(std::string(key));
}

const ParamDecl& ParamReader::decl(std::string_view key, ParamType type) const {
  const ParamDecl* d = kind_.param(key);
  if (d == nullptr)
    throw std::logic_error(
        fmt::format("stage kind {} reads '{}', which it does not declare", name_, key));
  const bool fits = d->type == type || (type == ParamType::text && d->type == ParamType::choice);
  if (!fits)
    throw std::logic_error(
        fmt::format("stage kind {} reads '{}' as another type than it declares", name_, key));
  return *d;
}

const nlohmann::json& ParamReader::value(const ParamDecl& d) {
  read_.emplace(d.name);
  if (has(d.name)) return params_.find(std::string(d.name)).value();
  auto it = defaults_.find(d.name);
  if (it == defaults_.end()) it = defaults_.emplace(std::string(d.name), param_default(d)).first;
  return it->second;
}

const nlohmann::json& ParamReader::raw(std::string_view key) {
  const ParamDecl* d = kind_.param(key);
  if (d == nullptr)
    throw std::logic_error(
        fmt::format("stage kind {} reads '{}', which it does not declare", name_, key));
  return value(*d);
}

double ParamReader::number(std::string_view key) {
  const ParamDecl& d = decl(key, ParamType::number);
  const auto& v = value(d);
  if (v.is_null()) fail("{}: '{}' is required", name_, key);
  if (!v.is_number()) fail("{}: '{}' must be a number, found {}", name_, key, v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail("{}: '{}' must be finite, found {}", name_, key, v.dump());
  if (!in_range(d, x)) fail("{}: '{}' must be in {}, found {}", name_, key, range_text(d), x);
  return x;
}

int ParamReader::integer(std::string_view key) {
  const ParamDecl& d = decl(key, ParamType::integer);
  const auto& v = value(d);
  if (v.is_null()) fail("{}: '{}' is required", name_, key);
  if (!v.is_number_integer()) fail("{}: '{}' must be an integer, found {}", name_, key, v.dump());
  const auto i = v.get<long long>();
  if (!in_range(d, static_cast<double>(i)))
    fail("{}: '{}' must be in {}, found {}", name_, key, range_text(d), i);
  return static_cast<int>(i);
}

bool ParamReader::boolean(std::string_view key) {
  const auto& v = value(decl(key, ParamType::boolean));
  if (v.is_null()) fail("{}: '{}' is required", name_, key);
  if (!v.is_boolean()) fail("{}: '{}' must be true or false, found {}", name_, key, v.dump());
  return v.get<bool>();
}

std::string ParamReader::text(std::string_view key) {
  const auto& v = value(decl(key, ParamType::text));
  if (v.is_null()) fail("{}: '{}' is required", name_, key);
  if (!v.is_string()) fail("{}: '{}' must be a string, found {}", name_, key, v.dump());
  return v.get<std::string>();
}

std::string ParamReader::choice(std::string_view key) {
  const ParamDecl& d = decl(key, ParamType::choice);
  const std::string s = text(key);
  const std::vector<std::string> choices = split_choices(d.choices);
  if (std::find(choices.begin(), choices.end(), s) == choices.end())
    fail("{}: '{}' must be one of {}, found '{}'{}", name_, key, join(choices, ", "), s,
         did_you_mean(s, choices));
  return s;
}

void ParamReader::finish() const {
  if (!params_.is_object()) return;
  std::vector<std::string> known;
  for (const ParamDecl& d : kind_.params)
    if (!d.planner) known.emplace_back(d.name);
  if (&kind_ == &kUndeclared) known.assign(read_.begin(), read_.end());
  for (const auto& [key, v] : params_.items()) {
    const ParamDecl* d = kind_.param(key);
    if (d == nullptr && &kind_ == &kUndeclared && read_.count(key)) continue;
    if (d == nullptr) fail("{}: unknown parameter '{}'{}", name_, key, did_you_mean(key, known));
    if (d->planner) fail("{}: '{}' is read by the planner and never reaches the stage", name_, key);
    if (!read_.count(key)) fail("{}: '{}' does not apply to this node", name_, key);
  }
}

}  // namespace relight::stages
