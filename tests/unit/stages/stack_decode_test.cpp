// The stack stage's decode path (issue 16, item 6: codes through a linearisation table, decoded
// on several threads, written straight into the mapped stack.rla) gives, bit for bit, the stack
// of the former path: io::read_image, linearise_gamma, Stack::set_image, write_stack. Over 8-bit
// RGB, grey and RGBA PNGs, a 16-bit PNG, a 16-bit TIFF and a float EXR in one capture; f32 and
// f16 (and auto, which keeps this mixed capture in f32); with and without an object mask; at
// image scale 1 and 0.5; linearise auto, gamma, none. An all-8-bit capture under auto is a u8
// stack of codes whose values are the f32 stack's, bit for bit.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "artifacts/stack.h"
#include "base/error.h"
#include "io/image_io.h"
#include "math/resize.h"
#include "stages/background.h"
#include "stages/stack.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;
namespace fs = std::filesystem;

namespace {

Image random_image(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image img(w, h, channels);
  for (float& v : img.data) v = u(rng);
  return img;
}

// The former stack stage, image by image.
Stack former(const std::vector<fs::path>& paths, const fs::path* mask, const std::string& linearise,
             double gamma, double scale, io::DType dtype) {
  const io::ImageInfo first = io::read_image_info(paths[0]);
  std::vector<std::uint32_t> index;
  if (mask)
    index = object_pixels(math::scale_area(object_mask_from_image(io::read_image(*mask),
                                                                  first.width, first.height,
                                                                  mask->string()),
                                           scale),
                          mask->string());
  Stack s = Stack::in_memory(static_cast<int>(paths.size()), math::scaled_extent(first.width, scale),
                             math::scaled_extent(first.height, scale), dtype, index);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    Image img = io::read_image(paths[i]);
    const std::string f = io::read_image_info(paths[i]).format;
    const bool integer = f == "png" || f == "tga" || f == "jpeg" || f == "tiff";
    if (linearise == "gamma" || (linearise == "auto" && integer)) linearise_gamma(img, gamma);
    s.set_image(static_cast<int>(i), math::scale_area(img, scale));
  }
  return s;
}

}  // namespace

TEST_CASE("stack stage: the table-and-mapped-file path equals the former path bit for bit") {
  const fs::path dir = fs::temp_directory_path() / "relight_stack_decode_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int w = 21, h = 14;
  std::vector<fs::path> paths;
  io::WriteOptions png8;
  png8.png_bit_depth = 8;
  const int channels[] = {3, 1, 4, 3, 3, 3, 3};
  for (int i = 0; i < 7; ++i) {
    const Image img = random_image(w, h, channels[i], 100 + i);
    const char* ext = i == 4 ? ".tif" : i == 5 ? ".exr" : ".png";
    paths.push_back(dir / fmt::format("light_{}{}", i, ext));
    io::write_image(paths.back(), img, i == 3 ? io::WriteOptions{} : png8);  // 3: 16-bit PNG
  }
  Image mask(w, h, 1, 0.0f);
  for (int y = 2; y < 11; ++y)
    for (int x = 3 + y % 3; x < 17; ++x) mask.at(x, y, 0) = 1.0f;
  const fs::path mask_path = dir / "mask.png";
  io::write_image(mask_path, mask);
  int cases = 0;
  for (const std::string linearise : {"auto", "gamma", "none"})
    for (const std::string precision : {"f32", "f16", "auto"})
      for (const bool masked : {false, true})
        for (const double scale : {1.0, 0.5}) {
          StageIO io;
          io.params = {{"precision", precision},
                       {"linearise", linearise},
                       {"gamma", 2.2},
                       {"image_scale", scale}};
          io.inputs["images"] = paths;
          if (masked) io.inputs["mask"] = {mask_path};
          io.output_dir = dir / fmt::format("out_{}", cases);
          fs::create_directories(io.output_dir);
          run_stack(io);
          const io::DType dtype = precision == "f16" ? io::DType::f16 : io::DType::f32;
          const Stack want =
              former(paths, masked ? &mask_path : nullptr, linearise, 2.2, scale, dtype);
          const auto got = masked ? Stack::map_file(io.output_dir / "stack.rla",
                                                    io.output_dir / "pixels.rla")
                                  : Stack::map_file(io.output_dir / "stack.rla");
          const StackView a = got.view(), b = want.view();
          CAPTURE(linearise);
          CAPTURE(precision);
          CAPTURE(masked);
          CAPTURE(scale);
          REQUIRE(a.dtype == dtype);  // auto: not every image is 8-bit
          REQUIRE(a.images == b.images);
          REQUIRE(a.width == b.width);
          REQUIRE(a.stored == b.stored);
          REQUIRE(a.bytes() == b.bytes());
          const void* pa = dtype == io::DType::f32 ? static_cast<const void*>(a.f32) : a.f16;
          const void* pb = dtype == io::DType::f32 ? static_cast<const void*>(b.f32) : b.f16;
          CHECK(std::memcmp(pa, pb, a.bytes()) == 0);
          CHECK_FALSE(fs::exists(io.output_dir / "stack.rla.partial"));
          ++cases;
        }
  CHECK(cases == 36);
  fs::remove_all(dir);
}

TEST_CASE("stack stage: 8-bit images under precision auto are a u8 stack of the f32 values") {
  const fs::path dir = fs::temp_directory_path() / "relight_stack_decode_u8";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int w = 23, h = 13;
  io::WriteOptions png8;
  png8.png_bit_depth = 8;
  std::vector<fs::path> paths;
  const int channels[] = {3, 1, 4, 3};
  for (int i = 0; i < 4; ++i) {
    paths.push_back(dir / fmt::format("light_{}.png", i));
    io::write_image(paths.back(), random_image(w, h, channels[i], 300 + i), png8);
  }
  // An 8-bit TIFF and a JPEG (write_image makes 16-bit TIFFs and no JPEG).
  cv::Mat bgr(h, w, CV_8UC3);
  cv::randu(bgr, 0, 256);
  paths.push_back(dir / "light_4.tif");
  REQUIRE(cv::imwrite(paths.back().string(), bgr));
  paths.push_back(dir / "light_5.jpg");
  REQUIRE(cv::imwrite(paths.back().string(), bgr));
  // The extremes: a black and a saturated image.
  paths.push_back(dir / "black.png");
  io::write_image(paths.back(), Image(w, h, 3, 0.0f), png8);
  paths.push_back(dir / "white.png");
  io::write_image(paths.back(), Image(w, h, 3, 1.0f), png8);
  REQUIRE(io::read_image_info(paths[4]).bits == 8);
  REQUIRE(io::read_image_info(paths[5]).bits == 8);
  Image mask(w, h, 1, 0.0f);
  for (int y = 1; y < 12; ++y)
    for (int x = 2 + y % 4; x < 20; ++x) mask.at(x, y, 0) = 1.0f;
  const fs::path mask_path = dir / "mask.png";
  io::write_image(mask_path, mask);
  int cases = 0;
  for (const std::string linearise : {"auto", "gamma", "none"})
    for (const bool masked : {false, true})
      for (const double scale : {1.0, 0.5}) {
        StageIO io;
        io.params = {{"precision", "auto"},
                     {"linearise", linearise},
                     {"gamma", 2.2},
                     {"image_scale", scale}};
        io.inputs["images"] = paths;
        if (masked) io.inputs["mask"] = {mask_path};
        io.output_dir = dir / fmt::format("out_{}", cases++);
        fs::create_directories(io.output_dir);
        run_stack(io);
        const Stack want =
            former(paths, masked ? &mask_path : nullptr, linearise, 2.2, scale, io::DType::f32);
        const auto got =
            masked ? Stack::map_file(io.output_dir / "stack.rla", io.output_dir / "pixels.rla")
                   : Stack::map_file(io.output_dir / "stack.rla");
        const StackView a = got.view(), b = want.view();
        CAPTURE(linearise);
        CAPTURE(masked);
        CAPTURE(scale);
        // Rescaled images are no longer codes: f32.
        REQUIRE(a.dtype == (scale == 1.0 ? io::DType::u8 : io::DType::f32));
        REQUIRE(a.stored == b.stored);
        REQUIRE(a.images == b.images);
        const std::size_t n = static_cast<std::size_t>(a.images) * a.stored_row_elements();
        std::vector<float> values(n);
        a.widen(0, n, values.data());
        CHECK(std::memcmp(values.data(), b.f32, n * sizeof(float)) == 0);
        if (a.dtype == io::DType::u8) {
          CHECK(fs::file_size(io.output_dir / "stack.rla") == 64 + io::kCodeTableBytes + n);
          CHECK(a.value(n - 1) == b.f32[n - 1]);  // the saturated image's last value
          CHECK(a.value(n - 1) == 1.0f);
        }
      }
  CHECK(cases == 12);
  fs::remove_all(dir);
}

TEST_CASE("stack stage: an image of another size fails naming it, leaving no partial file") {
  const fs::path dir = fs::temp_directory_path() / "relight_stack_decode_size";
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  std::vector<fs::path> paths;
  for (int i = 0; i < 5; ++i) {
    paths.push_back(dir / fmt::format("l{}.png", i));
    io::write_image(paths.back(), random_image(i == 3 ? 9 : 8, 6, 3, i));
  }
  StageIO io;
  io.params = nlohmann::json::object();
  io.inputs["images"] = paths;
  io.output_dir = dir / "out";
  CHECK_THROWS_WITH_AS(run_stack(io), doctest::Contains("l3.png: image is 9x6"), UserError);
  CHECK_FALSE(fs::exists(dir / "out" / "stack.rla"));
  CHECK_FALSE(fs::exists(dir / "out" / "stack.rla.partial"));
  fs::remove_all(dir);
}
