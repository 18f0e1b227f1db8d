// Round trips through every writable format, and the EXR specifics (half saturation, channel
// layouts, string attributes).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/image_io.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::max_abs_diff;
using relight::io::test::pattern;
using relight::io::test::ScratchDir;
using relight::io::test::user_error;

TEST_CASE("float EXR round trip keeps values exactly, 1e6 and 1e-6 included") {
  ScratchDir dir;
  for (int c : {1, 3, 4}) {
    Image img = pattern(7, 5, c, -2.0f, 50.0f);
    img.data[0] = 1e6f;
    img.data[1] = 1e-6f;
    const auto path = dir / fmt::format("f{}.exr", c);
    write_image(path, img, {.exr_pixel = ExrPixelType::float32});
    const Image back = read_image(path);
    CHECK(max_abs_diff(img, back) == 0.0);
    CHECK(back.data[0] == 1e6f);
    CHECK(back.data[1] == 1e-6f);
    const ImageInfo info = read_image_info(path);
    CHECK(info.width == 7);
    CHECK(info.height == 5);
    CHECK(info.channels == c);
    CHECK(info.format == "exr");
  }
}

TEST_CASE("half EXR saturates finite values beyond 65504 to 65504, never Inf") {
  ScratchDir dir;
  Image img(4, 1, 1);
  img.data = {1e6f, -1e6f, 65520.0f, 1e-6f};  // 65520 would round to Inf in a plain cast
  const auto path = dir / "h.exr";
  write_image(path, img, {.exr_pixel = ExrPixelType::half});
  const Image back = read_image(path);
  CHECK(back.data[0] == 65504.0f);
  CHECK(back.data[1] == -65504.0f);
  CHECK(back.data[2] == 65504.0f);
  // 1e-6 is a half subnormal (step 2^-24 = 5.96e-8): kept within half a step.
  CHECK(std::abs(back.data[3] - 1e-6f) <= 0.5f * std::ldexp(1.0f, -24));
  // The file really holds half channels.
  Imf::InputFile file(path.c_str());
  CHECK(file.header().channels().findChannel("Y")->type == Imf::HALF);
}

TEST_CASE("half EXR round trip of ordinary values is within half precision") {
  ScratchDir dir;
  const Image img = pattern(6, 4, 3, 0.0f, 100.0f);
  write_image(dir / "h3.exr", img, {.exr_pixel = ExrPixelType::half});
  const Image back = read_image(dir / "h3.exr");
  for (std::size_t i = 0; i < img.data.size(); ++i)
    CHECK(std::abs(back.data[i] - img.data[i]) <= std::abs(img.data[i]) * (1.0f / 2048.0f));
}

TEST_CASE("EXR channel names: 1 channel is Y, RGBA has A, files with other layouts read") {
  ScratchDir dir;
  write_image(dir / "y.exr", pattern(3, 2, 1));
  write_image(dir / "rgba.exr", pattern(3, 2, 4));
  {
    Imf::InputFile y((dir / "y.exr").c_str());
    CHECK(y.header().channels().findChannel("Y") != nullptr);
    Imf::InputFile rgba((dir / "rgba.exr").c_str());
    CHECK(rgba.header().channels().findChannel("A") != nullptr);
    CHECK(rgba.header().compression() == Imf::ZIP_COMPRESSION);
  }
  // A single channel of any name (a depth map, here of uint samples) is read as 1 channel.
  {
    Imf::Header header(2, 2);
    header.channels().insert("Z", Imf::Channel(Imf::UINT));  // uint samples read as floats
    std::vector<unsigned> z = {1, 2, 3, 4};
    Imf::FrameBuffer fb;
    fb.insert("Z", Imf::Slice(Imf::UINT, reinterpret_cast<char*>(z.data()), 4, 8));
    Imf::OutputFile out((dir / "z.exr").c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(2);
  }
  const Image z = read_image(dir / "z.exr");
  CHECK(z.channels == 1);
  CHECK(z.data == std::vector<float>{1, 2, 3, 4});
  // Luminance/chroma files come back as RGB.
  {
    std::vector<Imf::Rgba> px(4, Imf::Rgba(0.5f, 0.5f, 0.5f, 1.0f));
    Imf::RgbaOutputFile out((dir / "yc.exr").c_str(), 2, 2, Imf::WRITE_YC);
    out.setFrameBuffer(px.data(), 1, 2);
    out.writePixels(2);
  }
  const Image yc = read_image(dir / "yc.exr");
  CHECK(yc.channels == 3);
  CHECK(read_image_info(dir / "yc.exr").channels == 3);
  for (float v : yc.data) CHECK(v == doctest::Approx(0.5).epsilon(0.01));
  // A luminance/chroma file whose data window crosses its display window: the displayed part
  // of each (grey) data row, 0 elsewhere.
  {
    const Imath::Box2i display({0, 0}, {5, 3}), data({-4, 2}, {3, 7});  // even: subsampled
    Imf::Header header(display, data);
    std::vector<Imf::Rgba> px(8 * 6);
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 8; ++x) {
        const float v = 1.0f + static_cast<float>(y);
        px[static_cast<std::size_t>(y * 8 + x)] = Imf::Rgba(v, v, v, 1.0f);
      }
    Imf::RgbaOutputFile out((dir / "yc_window.exr").c_str(), header, Imf::WRITE_YC);
    out.setFrameBuffer(px.data() + 4 - 2 * 8, 1, 8);
    out.writePixels(6);
  }
  const Image ycw = read_image(dir / "yc_window.exr");
  REQUIRE(ycw.width == 6);
  REQUIRE(ycw.height == 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) {
      const float want = (x <= 3 && y >= 2) ? static_cast<float>(y - 1) : 0.0f;  // 1 + row y - 2
      CHECK(ycw.at(x, y, 1) == doctest::Approx(want).epsilon(0.01));
    }
  // A data window smaller than the display window is placed in the display window, 0 around
  // it (README, "Image files": what viewers show; io/exr.cpp read_exr).
  {
    Imf::Header header(Imath::Box2i({0, 0}, {9, 9}), Imath::Box2i({4, 5}, {5, 6}));
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    std::vector<float> y = {1, 2, 3, 4};
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice::Make(Imf::FLOAT, y.data(), header.dataWindow()));
    Imf::OutputFile out((dir / "window.exr").c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(2);
  }
  const Image w = read_image(dir / "window.exr");
  REQUIRE(w.width == 10);
  REQUIRE(w.height == 10);
  REQUIRE(w.channels == 1);
  CHECK(w.at(4, 5) == 1.0f);
  CHECK(w.at(5, 5) == 2.0f);
  CHECK(w.at(4, 6) == 3.0f);
  CHECK(w.at(5, 6) == 4.0f);
  double sum = 0;
  for (float v : w.data) sum += v;
  CHECK(sum == 10.0);  // nothing but the four data pixels
}

TEST_CASE("EXR string attributes are preserved") {
  ScratchDir dir;
  Image img = pattern(2, 2, 3);
  img.attributes["relight:source"] = "captures/egg.yaml";
  img.attributes["relight:stage"] = "hdr_merge v3";
  write_image(dir / "a.exr", img);
  const Image back = read_image(dir / "a.exr");
  CHECK(back.attributes.at("relight:source") == "captures/egg.yaml");
  CHECK(back.attributes.at("relight:stage") == "hdr_merge v3");
  img.attributes["channels"] = "x";
  CHECK(user_error([&] { write_image(dir / "b.exr", img); }) ==
        (dir / "b.exr").string() +
            ": attribute 'channels' clashes with a standard OpenEXR attribute");
  CHECK_FALSE(std::filesystem::exists(dir / "b.exr"));
}

TEST_CASE("PFM round trip is exact, RGB and grey") {
  ScratchDir dir;
  for (int c : {1, 3}) {
    const Image img = pattern(5, 3, c, -10.0f, 1e5f);
    const auto path = dir / fmt::format("p{}.pfm", c);
    write_image(path, img);
    CHECK(max_abs_diff(img, read_image(path)) == 0.0);
    CHECK(read_image_info(path).channels == c);
  }
  CHECK(user_error([&] { write_image(dir / "p4.pfm", pattern(2, 2, 4)); }) ==
        (dir / "p4.pfm").string() + ": PFM holds 1 or 3 channels, the image has 4");
}

TEST_CASE("Radiance HDR round trip is within RGBE precision and uses RLE") {
  ScratchDir dir;
  Image img = pattern(40, 6, 3, 0.0f, 3000.0f);
  for (int x = 0; x < 20; ++x)  // a flat region gives runs
    for (int c = 0; c < 3; ++c) img.at(x, 2, c) = 0.25f;
  img.at(0, 0, 0) = -1.0f;  // negative: written as 0
  const auto path = dir / "e.hdr";
  write_image(path, img);
  const Image back = read_image(path);
  REQUIRE(back.channels == 3);
  CHECK(back.at(0, 0, 0) == 0.0f);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float m = std::max({img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)});
      for (int c = 0; c < 3; ++c)
        CHECK(std::abs(back.at(x, y, c) - std::max(img.at(x, y, c), 0.0f)) <=
              m * (1.0f / 256.0f) + 1e-30f);
    }
  CHECK(back.at(5, 2, 1) == 0.25f);  // 0.25 = 128 * 2^-9 is exact in RGBE
  const std::string bytes = relight::io::test::read_bytes(path);
  const std::size_t data = bytes.find("+X 40\n") + 6;
  CHECK(bytes.substr(data, 4) == std::string("\x02\x02\x00\x28", 4));
  // Small flat regions compress: the run for the 20 equal pixels makes the file shorter than
  // flat storage.
  CHECK(bytes.size() - data < 40u * 6u * 4u);
  // Grey images are written as grey RGB.
  Image grey(8, 1, 1, 2.0f);
  write_image(dir / "g.hdr", grey);
  const Image g = read_image(dir / "g.hdr");
  CHECK(g.channels == 3);
  for (float v : g.data) CHECK(v == 2.0f);
}

TEST_CASE("PNG 8 and 16 bit round trips: clamped, rounded, RGB order kept") {
  ScratchDir dir;
  for (int c : {1, 3, 4}) {
    Image img(256, 1, c);
    for (int x = 0; x < 256; ++x)
      for (int k = 0; k < c; ++k) img.at(x, 0, k) = static_cast<float>((x + 40 * k) % 256) / 255;
    const auto p8 = dir / fmt::format("a8_{}.png", c);
    write_image(p8, img, {.png_bit_depth = 8});
    CHECK(max_abs_diff(img, read_image(p8)) < 1e-7);
    const auto p16 = dir / fmt::format("a16_{}.png", c);
    write_image(p16, img, {.png_bit_depth = 16});
    CHECK(max_abs_diff(img, read_image(p16)) < 1e-7);
    CHECK(read_image_info(p16).channels == c);
  }
  // Pure red stays red (no BGR leak), out-of-range values clamp, rounding is to nearest.
  Image rgb(3, 1, 3, 0.0f);
  rgb.at(0, 0, 0) = 1.0f;
  rgb.at(1, 0, 0) = 7.0f;
  rgb.at(1, 0, 2) = -3.0f;
  rgb.at(2, 0, 1) = 0.5f / 255.0f + 1e-4f;  // just above half a code: rounds up to 1
  write_image(dir / "red.png", rgb, {.png_bit_depth = 8});
  const Image r = read_image(dir / "red.png");
  CHECK(r.at(0, 0, 0) == 1.0f);
  CHECK(r.at(0, 0, 2) == 0.0f);
  CHECK(r.at(1, 0, 0) == 1.0f);
  CHECK(r.at(1, 0, 2) == 0.0f);
  CHECK(r.at(2, 0, 1) == doctest::Approx(1.0 / 255.0));
  CHECK(user_error([&] { write_image(dir / "x.png", rgb, {.png_bit_depth = 12}); }) ==
        (dir / "x.png").string() + ": PNG bit depth must be 8 or 16, got 12");
}

TEST_CASE("TIFF 16-bit round trip") {
  ScratchDir dir;
  for (int c : {1, 3, 4}) {
    Image img(300, 2, c);
    for (std::size_t i = 0; i < img.data.size(); ++i)
      img.data[i] = static_cast<float>((i * 997) % 65536) / 65535.0f;
    const auto path = dir / fmt::format("t{}.tif", c);
    write_image(path, img);
    CHECK(max_abs_diff(img, read_image(path)) < 1e-7);
    const ImageInfo info = read_image_info(path);
    CHECK(info.width == 300);
    CHECK(info.channels == c);
    CHECK(info.format == "tiff");
  }
}

TEST_CASE("TIFF 8-bit and float files written by OpenCV read as stored") {
  ScratchDir dir;
  cv::Mat u8(2, 3, CV_8UC3);
  for (int i = 0; i < 18; ++i) u8.data[i] = static_cast<std::uint8_t>(i * 15);
  cv::imwrite((dir / "u8.tif").string(), u8);
  const Image a = read_image(dir / "u8.tif");
  REQUIRE(a.channels == 3);
  // OpenCV stores B, G, R: channel 0 of the Image is the file's third sample.
  CHECK(a.at(0, 0, 0) * 255.0f == doctest::Approx(30.0));
  CHECK(a.at(0, 0, 2) * 255.0f == doctest::Approx(0.0));
  cv::Mat f32(2, 2, CV_32FC1);
  f32.at<float>(0, 0) = 1e5f;
  f32.at<float>(0, 1) = -3.5f;
  f32.at<float>(1, 0) = 1e-7f;
  f32.at<float>(1, 1) = 0.0f;
  cv::imwrite((dir / "f.tif").string(), f32);
  const Image f = read_image(dir / "f.tif");
  REQUIRE(f.channels == 1);
  CHECK(f.data == std::vector<float>{1e5f, -3.5f, 1e-7f, 0.0f});
}

TEST_CASE("writes refuse NaN and Inf, naming the file and the pixel, and write nothing") {
  ScratchDir dir;
  Image img(3, 2, 3, 0.5f);
  img.at(2, 1, 1) = std::nanf("");
  for (const char* ext : {".exr", ".pfm", ".hdr", ".png", ".tif"}) {
    const auto path = dir / fmt::format("n{}", ext);
    CHECK(user_error([&] { write_image(path, img); }) ==
          path.string() + ": refusing to write NaN at pixel (2, 1) channel 1");
    CHECK_FALSE(std::filesystem::exists(path));
  }
  img.at(2, 1, 1) = INFINITY;
  CHECK(user_error([&] { write_display_png(dir / "d.png", img); }) ==
        (dir / "d.png").string() + ": refusing to write Inf at pixel (2, 1) channel 1");
  CHECK(user_error([&] { write_image(dir / "x.jpg", pattern(2, 2, 3)); }) ==
        (dir / "x.jpg").string() +
            ": cannot write images with extension '.jpg': expected .exr, .pfm, .hdr, .png, .tif "
            "or .tiff");
  CHECK(std::filesystem::is_empty(dir.path()));  // no temporary files left behind
  // A failed write leaves an existing file as it was.
  const Image good = pattern(3, 2, 3);
  write_image(dir / "keep.exr", good);
  img.at(0, 0, 0) = std::nanf("");
  CHECK_THROWS_AS(write_image(dir / "keep.exr", img), UserError);
  CHECK(max_abs_diff(read_image(dir / "keep.exr"), good) == 0.0);
}

TEST_CASE("display PNG: exposure, clamp and the sRGB curve") {
  ScratchDir dir;
  Image img(4, 1, 3);
  const float in[4] = {0.0f, 0.09f, 0.25f, 4.0f};
  for (int x = 0; x < 4; ++x)
    for (int c = 0; c < 3; ++c) img.at(x, 0, c) = in[x];
  write_display_png(dir / "d.png", img, 1.0);  // x2: 0, 0.18, 0.5, 8
  const Image d = read_image(dir / "d.png");
  // sRGB(0.18) = 0.4614 -> code 118; sRGB(0.5) = 0.7354 -> code 188 (IEC 61966-2-1 values).
  CHECK(d.at(0, 0, 0) == 0.0f);
  CHECK(d.at(1, 0, 1) * 255.0f == doctest::Approx(118.0));
  CHECK(d.at(2, 0, 2) * 255.0f == doctest::Approx(188.0));
  CHECK(d.at(3, 0, 0) == 1.0f);
  CHECK(srgb_from_linear(0.0031308f) == doctest::Approx(0.04045).epsilon(1e-4));
  CHECK(srgb_from_linear(1.0f) == doctest::Approx(1.0));
}
