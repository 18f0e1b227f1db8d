// Camera exposure settings as people write them: shutter speeds, stops, apertures.
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "base/error.h"
#include "manifest/capture.h"

namespace relight::manifest {
namespace {

// An unsigned decimal "12", "0.5", ".5", "12." (no sign, no exponent), or nullopt.
std::optional<double> unsigned_decimal(std::string_view s) {
  if (s.empty()) return std::nullopt;
  bool digit = false, dot = false;
  for (char c : s) {
    if (c >= '0' && c <= '9') {
      digit = true;
    } else if (c == '.' && !dot) {
      dot = true;
    } else {
      return std::nullopt;
    }
  }
  if (!digit) return std::nullopt;
  double value = 0;
  std::string text(s);
  if (text.front() == '.') text.insert(text.begin(), '0');
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

// "a/b" or "a" with unsigned decimals a and b; nullopt when malformed. Sets `zero_divisor`.
std::optional<double> fraction(std::string_view s, bool& zero_divisor) {
  zero_divisor = false;
  auto slash = s.find('/');
  if (slash == std::string_view::npos) return unsigned_decimal(s);
  auto num = unsigned_decimal(s.substr(0, slash));
  auto den = unsigned_decimal(s.substr(slash + 1));
  if (!num || !den) return std::nullopt;
  if (*den == 0) {
    zero_divisor = true;
    return std::nullopt;
  }
  return *num / *den;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

double parse_shutter(std::string_view text) {
  constexpr const char* kExpected = "a positive shutter speed like 1/15, 0.5, 1.3\" or 2s";
  std::string_view s = trim(text);
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    bool sign_zero = false;
    auto magnitude = fraction(s.substr(1), sign_zero);
    if (s.front() == '-' && magnitude && *magnitude > 0)
      fail("expected {}, found '{}' (a negative exposure time)", kExpected, text);
    fail("expected {}, found '{}'", kExpected, text);
  }
  bool zero_divisor = false;
  std::optional<double> seconds;
  if (s.find('/') != std::string_view::npos) {
    seconds = fraction(s, zero_divisor);
    if (zero_divisor) fail("expected {}, found '{}' (division by zero)", kExpected, text);
  } else {
    std::string_view number = s;
    if (!number.empty() && (number.back() == '"' || number.back() == 's')) number.remove_suffix(1);
    seconds = unsigned_decimal(number);
  }
  if (!seconds) fail("expected {}, found '{}'", kExpected, text);
  if (*seconds == 0) fail("expected {}, found '{}' (a zero exposure time)", kExpected, text);
  if (!std::isfinite(*seconds)) fail("expected {}, found '{}'", kExpected, text);
  return *seconds;
}

double parse_stops(std::string_view text) {
  constexpr const char* kExpected = "an exposure offset in stops like +2/3, -1 or 0";
  std::string_view s = trim(text);
  double sign = 1;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    if (s.front() == '-') sign = -1;
    s.remove_prefix(1);
  }
  bool zero_divisor = false;
  auto value = fraction(s, zero_divisor);
  if (zero_divisor) fail("expected {}, found '{}' (division by zero)", kExpected, text);
  if (!value) fail("expected {}, found '{}'", kExpected, text);
  if (!std::isfinite(*value)) fail("expected {}, found '{}'", kExpected, text);
  return sign * *value;
}

double parse_aperture(std::string_view text) {
  constexpr const char* kExpected = "an aperture like f/5.6 or 5.6 (positive, at most 1000)";
  std::string_view s = trim(text);
  if (!s.empty() && (s.front() == 'f' || s.front() == 'F')) {
    s.remove_prefix(1);
    if (!s.empty() && s.front() == '/') s.remove_prefix(1);
  }
  auto value = unsigned_decimal(s);
  if (!value) fail("expected {}, found '{}'", kExpected, text);
  if (*value == 0 || !std::isfinite(*value) || *value > 1000)
    fail("expected {}, found '{}'", kExpected, text);
  return *value;
}

}  // namespace relight::manifest
