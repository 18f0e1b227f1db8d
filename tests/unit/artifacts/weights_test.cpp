#include "artifacts/weights.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "artifact_test_util.h"
#include "io/image_io.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

namespace {

Weights sample_weights(int k, int n) {
  Weights w;
  w.rotations = k;
  w.lights = n;
  for (int r = 0; r < k; ++r) w.angles_deg.push_back(-180.0 + 37.5 * r);
  for (int q = 0; q < k * n * 3; ++q) w.w.push_back(std::ldexp(1.0 + q * 0.013, q % 40 - 20));
  return w;
}

}  // namespace

TEST_CASE("weights: round trip keeps shape, angles and every weight to float precision") {
  ScratchDir dir;
  const Weights w = sample_weights(4, 7);
  write_weights(dir.path(), w);
  const Weights r = read_weights(dir / "weights.rla", dir / "weights.json");
  CHECK(r.rotations == 4);
  CHECK(r.lights == 7);
  CHECK(r.angles_deg == w.angles_deg);
  REQUIRE(r.w.size() == w.w.size());
  for (std::size_t q = 0; q < w.w.size(); ++q)
    CHECK(r.w[q] == static_cast<double>(static_cast<float>(w.w[q])));
  CHECK(r.at(3, 6, 2) == r.w.back());
  CHECK(r.at(1, 2, 1) == r.w[(1 * 7 + 2) * 3 + 1]);
}

TEST_CASE("weights: extremes: one rotation of one light, zeros and the largest float") {
  ScratchDir dir;
  Weights w;
  w.rotations = 1;
  w.lights = 1;
  w.angles_deg = {720.0};
  w.w = {0.0, -0.0, std::numeric_limits<float>::max()};
  write_weights(dir.path(), w);
  const Weights r = read_weights(dir / "weights.rla", dir / "weights.json");
  CHECK(r.w == w.w);
  CHECK(r.angles_deg == std::vector<double>{720.0});
}

TEST_CASE("weights: a weight that is not finite, or overflows float, is refused naming the file") {
  ScratchDir dir;
  Weights w = sample_weights(1, 2);
  w.w[4] = std::nan("");
  CHECK(names_file(user_error([&] { write_weights(dir.path(), w); }), dir / "weights.rla"));
  w.w[4] = 1e39;  // finite as double, Inf as float
  const std::string m = user_error([&] { write_weights(dir.path(), w); });
  CHECK(names_file(m, dir / "weights.rla"));
  CHECK(m.find("weight 4 is not finite") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "weights.rla"));
}

TEST_CASE("weights: a short, damaged or missing file gives an error naming it") {
  ScratchDir dir;
  write_weights(dir.path(), sample_weights(2, 3));
  const auto rla = dir / "weights.rla", json = dir / "weights.json";
  SUBCASE("short weights.rla") {
    truncate_to(rla, 64 + 10);
    CHECK(names_file(user_error([&] { read_weights(rla, json); }), rla));
  }
  SUBCASE("short weights.json") {
    truncate_to(json, 5);
    CHECK(names_file(user_error([&] { read_weights(rla, json); }), json));
  }
  SUBCASE("missing weights.json") {
    std::filesystem::remove(json);
    CHECK(names_file(user_error([&] { read_weights(rla, json); }), json));
  }
  SUBCASE("a NaN in the payload") {
    std::string bytes = read_bytes(rla);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bytes.data() + io::kArrayPayloadOffset + 4 * 5, &nan, 4);
    write_bytes(rla, bytes);
    const std::string m = user_error([&] { read_weights(rla, json); });
    CHECK(names_file(m, rla));
    CHECK(m.find("weight 5 is not finite") != std::string::npos);
  }
  SUBCASE("angles that do not match the rotations") {
    write_bytes(json, R"({"angles_deg": [0.0]})");
    const std::string m = user_error([&] { read_weights(rla, json); });
    CHECK(names_file(m, json));
    CHECK(m.find("1 angles for 2 rotations") != std::string::npos);
  }
  SUBCASE("an array of another shape") {
    const std::vector<float> v(2 * 3 * 4, 1.0f);
    io::write_array(rla, {io::DType::f32, {2, 3, 4}}, v.data());
    CHECK(user_error([&] { read_weights(rla, json); }) ==
          rla.string() + ": expected an f32 array [rotations, lights, 3] (or [1 + anchors, rotations, lights, 3] for near lights)");
  }
}
