// The frames' PNG encoder (io/png_writer.cpp) against a peer decoder: OpenCV's imdecode
// (libpng, which checks every chunk's CRC and the zlib stream) must give back the same bytes.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "io/codecs.h"
#include "io/image_io.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::ScratchDir;

namespace {

/// The RGB bytes OpenCV decodes from `png` (empty when it cannot).
std::vector<std::uint8_t> decode_rgb(const std::string& png, int& width, int& height) {
  const std::vector<std::uint8_t> bytes(png.begin(), png.end());
  const cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (m.empty() || m.type() != CV_8UC3) return {};
  width = m.cols;
  height = m.rows;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(m.cols) * m.rows * 3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(static_cast<std::size_t>(y) * m.cols + x) * 3 + c] = m.at<cv::Vec3b>(y, x)[2 - c];
  return rgb;
}

}  // namespace

TEST_CASE("the frames' PNG encoder: libpng reads back every byte, at every size and level") {
  std::mt19937 rng(7);
  for (const auto& [w, h] : {std::pair{1, 1}, {3, 2}, {17, 1}, {1, 9}, {64, 48}, {333, 101}}) {
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
    for (std::size_t i = 0; i < rgb.size(); ++i)  // noise, and smooth ramps that wrap in Up
      rgb[i] = (i / 3) % 2 == 0 ? static_cast<std::uint8_t>(rng())
                                : static_cast<std::uint8_t>(255 - (i * 7) % 256);
    for (int level : {0, 1, 9}) {
      const std::string png = detail::encode_rgb8_png("t.png", rgb.data(), w, h, level);
      int dw = 0, dh = 0;
      const std::vector<std::uint8_t> back = decode_rgb(png, dw, dh);
      CHECK(dw == w);
      CHECK(dh == h);
      CHECK(back == rgb);
    }
  }
  // Black and white extremes, and a file written through write_rgb8_png.
  ScratchDir dir;
  std::vector<std::uint8_t> bw(40 * 30 * 3);
  for (std::size_t i = 0; i < bw.size(); ++i) bw[i] = (i / 90) % 2 ? 255 : 0;
  write_rgb8_png(dir.path() / "bw.png", bw.data(), 40, 30, 1);
  const cv::Mat m = cv::imread((dir.path() / "bw.png").string(), cv::IMREAD_UNCHANGED);
  REQUIRE(m.type() == CV_8UC3);
  CHECK(m.at<cv::Vec3b>(0, 0)[0] == 0);
  CHECK(m.at<cv::Vec3b>(1, 0)[1] == 255);
}

TEST_CASE("the frames' PNG encoder: bad sizes and levels are errors naming the file") {
  const std::uint8_t px[3] = {1, 2, 3};
  CHECK_THROWS_WITH_AS(detail::encode_rgb8_png("a.png", px, 0, 1, 1),
                       "a.png: cannot encode an empty 0x1 image as .png", UserError);
  CHECK_THROWS_WITH_AS(detail::encode_rgb8_png("a.png", px, 1, 1, 10),
                       "a.png: PNG compression level must be 0-9, got 10", UserError);
}
