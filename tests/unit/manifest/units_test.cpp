// Shutter speeds, stops and apertures as written on cameras.
#include <doctest/doctest.h>

#include <string>

#include "base/error.h"
#include "manifest/capture.h"

using relight::UserError;
using relight::manifest::parse_aperture;
using relight::manifest::parse_shutter;
using relight::manifest::parse_stops;

namespace {
std::string error_of(double (*fn)(std::string_view), const std::string& text) {
  try {
    fn(text);
  } catch (const UserError& e) {
    return e.what();
  }
  return "(no error)";
}
const std::string kShutter = "expected a positive shutter speed like 1/15, 0.5, 1.3\" or 2s, ";
}  // namespace

TEST_CASE("parse_shutter reads the forms cameras show") {
  CHECK(parse_shutter("1/15") == doctest::Approx(1.0 / 15.0).epsilon(1e-15));
  CHECK(parse_shutter("1/4000") == doctest::Approx(0.00025).epsilon(1e-15));
  CHECK(parse_shutter("0.5") == 0.5);
  CHECK(parse_shutter(".5") == 0.5);
  CHECK(parse_shutter("1.3\"") == doctest::Approx(1.3).epsilon(1e-15));
  CHECK(parse_shutter("2s") == 2.0);
  CHECK(parse_shutter("30") == 30.0);
  CHECK(parse_shutter("1/2.5") == doctest::Approx(0.4).epsilon(1e-15));
  CHECK(parse_shutter(" 1/60 ") == doctest::Approx(1.0 / 60.0).epsilon(1e-15));
}

TEST_CASE("parse_shutter names the problem") {
  CHECK(error_of(parse_shutter, "0") == kShutter + "found '0' (a zero exposure time)");
  CHECK(error_of(parse_shutter, "0/5") == kShutter + "found '0/5' (a zero exposure time)");
  CHECK(error_of(parse_shutter, "-1/30") == kShutter + "found '-1/30' (a negative exposure time)");
  CHECK(error_of(parse_shutter, "1/0") == kShutter + "found '1/0' (division by zero)");
  CHECK(error_of(parse_shutter, "abc") == kShutter + "found 'abc'");
  CHECK(error_of(parse_shutter, "nan") == kShutter + "found 'nan'");
  CHECK(error_of(parse_shutter, "inf") == kShutter + "found 'inf'");
  CHECK(error_of(parse_shutter, "") == kShutter + "found ''");
  CHECK(error_of(parse_shutter, "1/") == kShutter + "found '1/'");
  CHECK(error_of(parse_shutter, "1e3") == kShutter + "found '1e3'");
  CHECK(error_of(parse_shutter, "2 s") == kShutter + "found '2 s'");
}

TEST_CASE("parse_stops reads signed fractions") {
  CHECK(parse_stops("+2/3") == doctest::Approx(2.0 / 3.0).epsilon(1e-15));
  CHECK(parse_stops("-1") == -1.0);
  CHECK(parse_stops("0") == 0.0);
  CHECK(parse_stops("-1/3") == doctest::Approx(-1.0 / 3.0).epsilon(1e-15));
  CHECK(parse_stops("1.5") == 1.5);
  const std::string e = "expected an exposure offset in stops like +2/3, -1 or 0, found ";
  CHECK(error_of(parse_stops, "+2/0") == e + "'+2/0' (division by zero)");
  CHECK(error_of(parse_stops, "two") == e + "'two'");
  CHECK(error_of(parse_stops, "+-1") == e + "'+-1'");
}

TEST_CASE("parse_aperture reads f-numbers") {
  CHECK(parse_aperture("f/5.6") == 5.6);
  CHECK(parse_aperture("F8") == 8.0);
  CHECK(parse_aperture("11") == 11.0);
  const std::string e = "expected an aperture like f/5.6 or 5.6 (positive, at most 1000), found ";
  CHECK(error_of(parse_aperture, "f/0") == e + "'f/0'");
  CHECK(error_of(parse_aperture, "f/") == e + "'f/'");
  CHECK(error_of(parse_aperture, "f/1001") == e + "'f/1001'");
}
