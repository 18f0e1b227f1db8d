// Damaged files of every format: every truncation length of a small file and many seeded
// random byte flips either decode or throw UserError, never crash or throw anything else
// (run under ASan + UBSan in CI). A successful decode must be a complete image of the size
// the header gives.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "io/image_io.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::pattern;
using relight::io::test::read_bytes;
using relight::io::test::ScratchDir;
using relight::io::test::write_bytes;

namespace {

/// Reads `bytes` as a file named `name`; returns true when it decoded, false on a UserError.
bool try_read(const ScratchDir& dir, const std::string& name, const std::string& bytes) {
  write_bytes(dir / name, bytes);
  try {
    const Image img = read_image(dir / name);
    REQUIRE(img.width > 0);
    REQUIRE(img.height > 0);
    REQUIRE(img.data.size() == img.pixel_count() * static_cast<std::size_t>(img.channels));
    return true;
  } catch (const UserError& e) {
    const std::string message = e.what();
    REQUIRE(message.rfind((dir / name).string() + ": ", 0) == 0);  // names the file
  }
  try {
    read_image_info(dir / name);
  } catch (const UserError&) {
  }
  return false;
}

std::vector<std::pair<std::string, std::string>> sample_files(const ScratchDir& dir) {
  std::vector<std::pair<std::string, std::string>> files;
  Image smooth(12, 9, 3);
  for (std::size_t i = 0; i < smooth.data.size(); ++i)
    smooth.data[i] = static_cast<float>(i % 13) / 13;
  const Image noisy = pattern(12, 9, 3, 0.0f, 5.0f);
  write_image(dir / "s.exr", smooth, {.exr_pixel = ExrPixelType::half});
  write_image(dir / "s.pfm", noisy);
  write_image(dir / "s.hdr", noisy);
  write_image(dir / "s.png", smooth, {.png_bit_depth = 8});
  write_image(dir / "s.tif", smooth);
  for (const char* n : {"s.exr", "s.pfm", "s.hdr", "s.png", "s.tif"})
    files.emplace_back(n, read_bytes(dir / n));
  cv::Mat m(9, 12, CV_8UC3);
  cv::randu(m, 0, 255);
  std::vector<std::uint8_t> jpg;
  REQUIRE(cv::imencode(".jpg", m, jpg));
  files.emplace_back("s.jpg", std::string(jpg.begin(), jpg.end()));
  std::string tga = std::string("\0\0\x0a\0\0\0\0\0\0\0\0\0\x0c\0\x09\0\x18\0", 18);
  for (int i = 0; i < 12 * 9; i += 4) tga += std::string("\x83\x10\x20\x30", 4);  // RLE runs
  files.emplace_back("s.tga", tga);
  return files;
}

}  // namespace

TEST_CASE("every truncation of a small file fails cleanly") {
  ScratchDir dir;
  for (const auto& [name, bytes] : sample_files(dir)) {
    CAPTURE(name);
    REQUIRE(try_read(dir, "whole_" + name, bytes));
    int decoded = 0;
    for (std::size_t n = 0; n < bytes.size(); ++n)
      decoded += try_read(dir, "cut_" + name, bytes.substr(0, n));
    // Only formats that tolerate trailing-data loss may decode a cut file: none of ours.
    CHECK(decoded == 0);
  }
}

TEST_CASE("random byte flips never crash") {
  ScratchDir dir;
  std::mt19937 rng(12345);
  for (const auto& [name, bytes] : sample_files(dir)) {
    CAPTURE(name);
    for (int trial = 0; trial < 150; ++trial) {
      std::string bad = bytes;
      const int flips = 1 + trial % 4;
      for (int k = 0; k < flips; ++k) {
        // Half the flips hit the first 64 bytes (headers), half anywhere.
        const std::size_t limit = trial % 2 ? bad.size() : std::min<std::size_t>(64, bad.size());
        bad[std::uniform_int_distribution<std::size_t>(0, limit - 1)(rng)] ^=
            static_cast<char>(1 << std::uniform_int_distribution<int>(0, 7)(rng));
      }
      try_read(dir, "flip_" + name, bad);
    }
  }
}
