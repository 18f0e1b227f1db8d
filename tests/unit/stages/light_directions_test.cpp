#include "stages/light_directions.h"

#include <doctest/doctest.h>

#include "base/error.h"

using namespace relight::stages;
using namespace relight::artifacts;

TEST_CASE("light directions: count line, normalisation and both conventions") {
  const char* text = "# lights\n3\n0 0 2\n1, 0, 0\n\n0\t-3\t0\n";
  auto from = parse_light_directions(text, "l.txt", DirectionConvention::from_object, 3);
  REQUIRE(from.size() == 3);
  CHECK(from[0].z == doctest::Approx(1.0));
  CHECK(from[1].x == doctest::Approx(1.0));
  CHECK(from[2].y == doctest::Approx(-1.0));
  auto toward = parse_light_directions(text, "l.txt", DirectionConvention::toward_object);
  REQUIRE(toward.size() == 3);
  CHECK(toward[0].z == doctest::Approx(-1.0));
  CHECK(toward[2].y == doctest::Approx(1.0));
  // No count line is fine too.
  CHECK(
      parse_light_directions("0 1 0\n1 1 0\n", "m.txt", DirectionConvention::from_object).size() ==
      2);
}

TEST_CASE("light directions: the UW photometric-stereo file format reads as 12 unit vectors") {
  const char* text =
      "12\n0.403259 0.480808 0.778592\n0.0982272 0.163712 0.981606\n"
      "-0.0654826 0.180077 0.98147\n-0.127999 0.431998 0.892745\n-0.328606 0.485085 0.810377\n"
      "-0.110339 0.53593 0.837021\n0.239071 0.41439 0.878138\n0.0642302 0.417497 0.906406\n"
      "0.12931 0.339438 0.931698\n0.0323953 0.340151 0.939813\n0.0985318 0.0492659 0.993914\n"
      "-0.16119 0.354617 0.921013\n";
  auto d = parse_light_directions(text, "lights.txt", DirectionConvention::from_object, 12);
  REQUIRE(d.size() == 12);
  for (auto v : d) CHECK(relight::math::length(v) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(d[0].x == doctest::Approx(0.403259).epsilon(1e-5));
}

TEST_CASE("light directions: errors name the file, line and what was found") {
  auto parse = [](const char* t, std::optional<int> n = std::nullopt) {
    return parse_light_directions(t, "dirs.txt", DirectionConvention::from_object, n);
  };
  CHECK_THROWS_WITH_AS(parse("1 0 0\n0 0 0\n"),
                       "dirs.txt:2: light 1 has the zero vector as its direction; expected a "
                       "non-zero vector",
                       relight::UserError);
  CHECK_THROWS_WITH_AS(parse("3\n1 0 0\n0 1 0\n"),
                       "dirs.txt:1: the count line says 3 lights, but 2 follow",
                       relight::UserError);
  CHECK_THROWS_WITH_AS(parse("1 0 0\n0 1 0\n", 3),
                       "dirs.txt: expected 3 light directions (one per image), found 2",
                       relight::UserError);
  CHECK_THROWS_WITH_AS(parse("1 0\n"), "dirs.txt:1: expected three numbers 'x y z', found 2",
                       relight::UserError);
  CHECK_THROWS_WITH_AS(parse("1 0 zz\n"), "dirs.txt:1: expected numbers, found 'zz'",
                       relight::UserError);
  CHECK_THROWS_WITH_AS(parse("# nothing\n\n"), "dirs.txt: no lights found (the file is empty)",
                       relight::UserError);
}

TEST_CASE("light intensities: rgb or grey lines, positive, one per image") {
  auto v = parse_light_intensities("2\n1 2 3\n0.5\n", "int.txt", 2);
  REQUIRE(v.size() == 2);
  CHECK(v[0][1] == 2.0);
  CHECK(v[1][2] == 0.5);
  // A file of single values without a count line is not mistaken for one with a count.
  CHECK(parse_light_intensities("3\n1\n1\n", "int.txt", 3).size() == 3);
  CHECK_THROWS_WITH_AS(parse_light_intensities("1 0 1\n", "int.txt", 1),
                       "int.txt:1: light intensities must be > 0, found 0", relight::UserError);
  CHECK_THROWS_WITH_AS(parse_light_intensities("1 1 1\n", "int.txt", 2),
                       "int.txt: expected 2 light intensities (one per image), found 1",
                       relight::UserError);
}

TEST_CASE("light set JSON round trip and validation") {
  LightSet s;
  s.directions = {{0, 1, 0}, {1, 0, 0}};
  s.intensities = {{1, 2, 3}, {4, 5, 6}};
  LightSet r = light_set_from_json(light_set_to_json(s), "d.json");
  CHECK(r.directions[1].x == 1.0);
  CHECK(r.intensities[1][2] == 6.0);
  auto j = light_set_to_json(s);
  j["directions"][0] = {0, 2, 0};
  CHECK_THROWS_WITH_AS(light_set_from_json(j, "d.json"),
                       "d.json: directions[0] must be a unit vector, found length 2",
                       relight::UserError);
}
