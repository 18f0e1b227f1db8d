#include "artifacts/stack.h"

#include <doctest/doctest.h>

#include "artifact_test_util.h"
#include "io/image_io.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

namespace {

/// Image i of a W x H stack: a different value per image, pixel and channel.
Image sample_image(int i, int w, int h) {
  Image img(w, h, 3);
  for (std::size_t q = 0; q < img.data.size(); ++q)
    img.data[q] = static_cast<float>(i) + 0.001f * static_cast<float>(q);
  return img;
}

}  // namespace

TEST_CASE("stack: full f32 stack round trip through stack.rla, planar [N, 3, H, W]") {
  ScratchDir dir;
  const int n = 3, w = 5, h = 4;
  Stack s = Stack::in_memory(n, w, h, io::DType::f32);
  for (int i = 0; i < n; ++i) s.set_image(i, sample_image(i, w, h));
  write_stack(dir / "stack.rla", s);
  const Stack m = Stack::map_file(dir / "stack.rla");
  const StackView v = m.view();
  CHECK(v.images == n);
  CHECK(v.width == w);
  CHECK(v.height == h);
  CHECK_FALSE(v.compacted());
  CHECK(v.bytes() == static_cast<std::size_t>(n) * 3 * w * h * 4);
  for (int i = 0; i < n; ++i) CHECK(stack_image(v, i).data == sample_image(i, w, h).data);
  // Planar: element (image 1, channel 2, pixel 7) at (1 * 3 + 2) * P + 7.
  CHECK(v.f32[(1 * 3 + 2) * 20 + 7] == sample_image(1, w, h).data[7 * 3 + 2]);
}

TEST_CASE("stack: compacted f16 stack with its pixel list, extremes saturate to the half range") {
  ScratchDir dir;
  const int w = 4, h = 3;
  const std::vector<std::uint32_t> keep = {0, 5, 11};  // first pixel, middle, last
  Stack s = Stack::in_memory(2, w, h, io::DType::f16, keep);
  Image big(w, h, 3, 1e9f);  // beyond the largest half: stored as 65504
  Image zero(w, h, 3, 0.0f);
  s.set_image(0, big);
  s.set_image(1, zero);
  write_stack(dir / "stack.rla", s);
  write_pixel_list(dir / "pixels.rla", s);
  io::MappedArray list(dir / "pixels.rla");
  CHECK(list.shape() == std::vector<std::uint64_t>{3, 4});
  const Stack m = Stack::map_file(dir / "stack.rla", dir / "pixels.rla");
  const StackView v = m.view();
  REQUIRE(v.compacted());
  CHECK(v.stored_pixels() == 3);
  CHECK(std::vector<std::uint32_t>(v.pixel_index, v.pixel_index + 3) == keep);
  const Image back = stack_image(v, 0);
  CHECK(back.at(0, 0, 0) == 65504.0f);
  CHECK(back.at(3, 2, 2) == 65504.0f);
  CHECK(back.at(1, 0, 0) == 0.0f);  // not stored: 0
  CHECK(stack_image(v, 1).data == zero.data);
}

TEST_CASE("stack: short or mismatched stack and pixel files give errors naming the file") {
  ScratchDir dir;
  const auto st = dir / "stack.rla", px = dir / "pixels.rla";
  Stack s = Stack::in_memory(2, 4, 3, io::DType::f32, {1, 2});
  write_stack(st, s);
  write_pixel_list(px, s);
  CHECK(names_file(user_error([&] { Stack::map_file(st); }), st));  // compacted, no list
  Stack full = Stack::in_memory(2, 4, 3, io::DType::f32);
  write_stack(dir / "full.rla", full);
  CHECK(names_file(user_error([&] { Stack::map_file(dir / "full.rla", px); }), px));
  Stack other = Stack::in_memory(2, 4, 3, io::DType::f32, {1, 2, 3});
  write_pixel_list(dir / "other.rla", other);
  CHECK(user_error([&] { Stack::map_file(st, dir / "other.rla"); }) ==
        (dir / "other.rla").string() + ": the pixel list holds 3 pixels, but the stack " +
            st.string() + " stores 2");
  truncate_to(st, 80);
  CHECK(names_file(user_error([&] { Stack::map_file(st, px); }), st));
  const std::vector<float> v(6, 0.0f);
  io::write_array(st, {io::DType::f32, {2, 3}}, v.data());
  CHECK(names_file(user_error([&] { Stack::map_file(st); }), st));
}

TEST_CASE("stack: object_pixels keeps the non-zero mask pixels and refuses an empty mask") {
  Image mask(3, 2, 1, 0.0f);
  mask.data[2] = 0.25f;
  mask.data[5] = 1.0f;
  CHECK(object_pixels(mask, "m.png") == std::vector<std::uint32_t>{2, 5});
  CHECK(user_error([] { object_pixels(Image(3, 2, 1, 0.0f), "m.png"); }) ==
        "m.png: the object mask has no object pixel (all black)");
}
