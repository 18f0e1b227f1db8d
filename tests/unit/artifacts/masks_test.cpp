#include "artifacts/masks.h"

#include <doctest/doctest.h>

#include "artifact_test_util.h"
#include "io/image_io.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

TEST_CASE("masks: masks.rla round trip [N, H, W], an empty mask and a full one") {
  ScratchDir dir;
  MaskBasis b{6, 3, 3, {}};
  b.member.assign(3 * 18, 0);
  for (int q = 0; q < 18; ++q) b.member[18 + q] = 1;     // mask 1: whole sphere
  for (int q = 0; q < 18; q += 5) b.member[36 + q] = 1;  // mask 2: a few pixels
  write_masks(dir / "masks.rla", b);
  io::MappedArray a(dir / "masks.rla");
  CHECK(a.shape() == std::vector<std::uint64_t>{3, 3, 6});
  const MaskBasis r = read_masks(dir / "masks.rla");
  CHECK(r.count == 3);
  CHECK(r.height == 3);
  CHECK(r.width == 6);
  CHECK(r.member == b.member);
  CHECK(r.pixels(0) == 0);
  CHECK(r.pixels(1) == 18);
  CHECK(r.pixels(2) == 4);
  CHECK(r.in(2, 5, 0));        // pixel (5, 0) = member 5 of mask 2
  CHECK_FALSE(r.in(2, 0, 1));  // pixel (0, 1) = member 6
}

TEST_CASE("masks: a value other than 0 and 1, a wrong shape or a short file name the file") {
  ScratchDir dir;
  const auto p = dir / "masks.rla";
  std::vector<float> v = {0, 1, 0.5f, 1};
  io::write_array(p, {io::DType::f32, {1, 2, 2}}, v.data());
  CHECK(user_error([&] { read_masks(p); }) ==
        p.string() + ": element 2 is 0.5, expected 0 or 1 (a mask member flag)");
  io::write_array(p, {io::DType::f32, {2, 2}}, v.data());
  CHECK(user_error([&] { read_masks(p); }) ==
        p.string() + ": expected an f32 mask array [masks, height, width]");
  MaskBasis b{2, 2, 1, {1, 0, 0, 1}};
  write_masks(p, b);
  truncate_to(p, 64 + 3);
  CHECK(names_file(user_error([&] { read_masks(p); }), p));
}
