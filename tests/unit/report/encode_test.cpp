// The report's encoders: base64 against the RFC 4648 vectors, the stored-deflate PNG writer
// against an independent decoder (io::read_image), and the weights viewer's 16-bit log codes.
#include "report/encode.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>

#include "base/files.h"
#include "io/image_io.h"
#include "report_test_util.h"

namespace fs = std::filesystem;
using namespace relight;
using report::test::pattern;
using report::test::TempDir;

namespace {

void check_round_trip(int w, int h, const fs::path& dir) {
  const report::Rgb8 im = pattern(w, h);
  const fs::path p = dir / "t.png";
  write_file_atomic(p, report::png_bytes(im));
  const Image back = io::read_image(p);
  REQUIRE(back.width == w);
  REQUIRE(back.height == h);
  REQUIRE(back.channels == 3);
  int wrong = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        if (static_cast<int>(back.at(x, y, c) * 255.0f + 0.5f) != im.px(x, y)[c]) ++wrong;
  CHECK(wrong == 0);
}

}  // namespace

TEST_CASE("report: base64 matches the RFC 4648 test vectors") {
  CHECK(report::base64("") == "");
  CHECK(report::base64("f") == "Zg==");
  CHECK(report::base64("fo") == "Zm8=");
  CHECK(report::base64("foo") == "Zm9v");
  CHECK(report::base64("foob") == "Zm9vYg==");
  CHECK(report::base64("fooba") == "Zm9vYmE=");
  CHECK(report::base64("foobar") == "Zm9vYmFy");
  CHECK(report::base64(std::string("\xff\x00\xfe", 3)) == "/wD+");
}

TEST_CASE("report: the PNG writer round-trips through the io decoder (one and many blocks)") {
  TempDir t;
  check_round_trip(1, 1, t.path);
  check_round_trip(5, 3, t.path);
  check_round_trip(300, 120, t.path);  // 108120 raw bytes: two stored deflate blocks
}

TEST_CASE("report: weight codes keep 3e-4 relative precision over 8 decades, sign and zero") {
  const double scale = 37.5;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> decade(-7.9, 0.0);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const double w = scale * std::pow(10.0, decade(rng)) * (i % 3 == 0 ? -1 : 1);
    const double back = report::weight_from_code(report::weight_code(w, scale), scale);
    worst = std::max(worst, std::fabs(back - w) / std::fabs(w));
    CHECK((back < 0) == (w < 0));
  }
  CHECK(worst < 3e-4);
  CHECK(worst > 1e-6);  // it is a quantisation, not the identity
  CHECK(report::weight_code(0.0, scale) == 0);
  CHECK(report::weight_from_code(0, scale) == 0.0);
  CHECK(report::weight_from_code(report::weight_code(scale, scale), scale) ==
        doctest::Approx(scale));
  // Below the range: the smallest code, not 0 (a tiny weight is not no weight).
  const std::uint16_t tiny = report::weight_code(scale * 1e-12, scale);
  CHECK(tiny == 1);
  CHECK(report::weight_from_code(tiny, scale) == doctest::Approx(scale * 1e-8));
}
