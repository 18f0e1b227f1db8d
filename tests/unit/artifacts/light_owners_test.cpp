#include "artifacts/light_owners.h"

#include <doctest/doctest.h>

#include "artifact_test_util.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

TEST_CASE("light owners: lights.json round trip, several lights per condition") {
  ScratchDir dir;
  const auto p = dir / "lights.json";
  LightOwners o;
  o.method = "importance";
  o.condition = {0, 0, 0, 1, 2};
  o.ids = {"window", "lamp", "dark"};
  o.share = {0.5, 0.25, 0.25, 1.0, 1.0};
  write_light_owners(p, o);
  CHECK(read_bytes(p).back() == '\n');
  const LightOwners r = read_light_owners(p);
  CHECK(r.method == o.method);
  CHECK(r.condition == o.condition);
  CHECK(r.ids == o.ids);
  CHECK(r.share == o.share);
}

TEST_CASE("light owners: only 'condition' is required, bad or short files name the file") {
  ScratchDir dir;
  const auto p = dir / "lights.json";
  write_bytes(p, R"({"condition": [1, 0]})");
  CHECK(read_light_owners(p).condition == std::vector<int>{1, 0});
  CHECK(read_light_owners(p).ids.empty());
  write_bytes(p, R"({"condition": [0, -1]})");
  CHECK(user_error([&] { read_light_owners(p); }) ==
        p.string() + ": condition[1] must be a condition index >= 0, found -1");
  write_bytes(p, R"({"condition": [0, 0.5]})");
  CHECK(names_file(user_error([&] { read_light_owners(p); }), p));
  write_bytes(p, R"({"method": "x"})");
  CHECK(names_file(user_error([&] { read_light_owners(p); }), p));
  write_bytes(p, R"({"condition": [0], "ids": [3]})");
  CHECK(names_file(user_error([&] { read_light_owners(p); }), p));
  write_bytes(p, R"({"condition": [0, 1)");
  CHECK(names_file(user_error([&] { read_light_owners(p); }), p));
  std::filesystem::remove(p);
  CHECK(names_file(user_error([&] { read_light_owners(p); }), p));
}
