#include "artifacts/truth_record.h"

#include <doctest/doctest.h>

#include <limits>

#include "artifact_test_util.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

TEST_CASE("truth record: round trip keeps the writer's key order, linear_scale extremes") {
  ScratchDir dir;
  const auto p = dir / "light_stage.json";
  for (double s : {1.0, std::numeric_limits<double>::min(), 1e300}) {
    nlohmann::ordered_json r;
    r["kind"] = "light_stage";
    r["lights"] = 3;
    r["linear_scale"] = s;
    write_truth_record(p, r);
    CHECK(read_bytes(p) == r.dump(2) + "\n");
    CHECK(read_bytes(p).find("\"kind\"") < read_bytes(p).find("\"lights\""));
    CHECK(read_linear_scale(p) == s);
  }
}

TEST_CASE("truth record: a bad linear_scale is refused on write and on read, naming the file") {
  ScratchDir dir;
  const auto p = dir / "office_room.json";
  nlohmann::ordered_json r;
  r["linear_scale"] = 0.0;
  CHECK(user_error([&] { write_truth_record(p, r); }) ==
        p.string() + ": linear_scale must be a positive finite number, found 0");
  CHECK_FALSE(std::filesystem::exists(p));
  r["linear_scale"] = "big";
  CHECK(names_file(user_error([&] { write_truth_record(p, r); }), p));
  write_bytes(p, R"({"linear_scale": -2})");
  CHECK(user_error([&] { read_linear_scale(p); }) ==
        p.string() + ": linear_scale must be a positive finite number, found -2");
  write_bytes(p, R"({"kind": "office_room"})");
  CHECK(user_error([&] { read_linear_scale(p); }) ==
        p.string() +
            ": expected a number field linear_scale (radiance -> linear image units), found none");
  write_bytes(p, R"({"linear_scale": 2.5, "ki)");
  CHECK(names_file(user_error([&] { read_linear_scale(p); }), p));
  std::filesystem::remove(p);
  CHECK(names_file(user_error([&] { read_linear_scale(p); }), p));
}
