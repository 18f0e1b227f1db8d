// Inputs the libFuzzer harnesses (tests/fuzz/) found that broke a reader, one test each, so the
// fix stays. The fuzz inputs themselves are kept in tests/fuzz/corpus/TARGET/regress-* and
// replayed by every scripts/fuzz run (undefined behaviour that a GCC build does not show, e.g.
// a float-to-size_t conversion out of range, is caught there by clang's UBSan).
#include <doctest/doctest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "base/error.h"
#include "io/image_io.h"
#include "io/number_table.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::ScratchDir;
using relight::io::test::user_error;
using relight::io::test::write_bytes;

namespace {

/// Peak resident memory of this process so far (KiB).
long peak_rss_kib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

/// Reads the file in a child process (whose peak memory starts at the parent's current
/// resident size, so earlier tests do not hide it) and checks that the read is refused with a
/// UserError containing `expected` and raised the peak by less than 32 MiB: a header of a few
/// bytes claiming a large image must be refused before the image (here 128 MiB or more) is
/// allocated.
void refused_without_allocating(const ScratchDir& dir, const std::string& name,
                                const std::string& bytes, const std::string& expected) {
  write_bytes(dir / name, bytes);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const long before = peak_rss_kib();
    int status = 2;  // no UserError, or not the expected one
    try {
      read_image(dir / name);
    } catch (const UserError& e) {
      if (std::string(e.what()).find(expected) != std::string::npos) status = 0;
    } catch (...) {
    }
    if (status == 0 && peak_rss_kib() - before >= 32 * 1024) status = 1;
    _exit(status);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  INFO(name << ": 1 = the read allocated 32 MiB or more, 2 = no UserError with '" << expected
            << "'");
  CHECK(WEXITSTATUS(status) == 0);
}

}  // namespace

TEST_CASE("a short PFM, TGA or Radiance file claiming a large image is refused before allocating") {
  // Found by fuzz_image_pfm, fuzz_image_tga and fuzz_image_hdr: each reader allocated the
  // image (up to 3 GiB for 2^28 pixels) before checking that the file holds its pixels.
  ScratchDir dir;
  refused_without_allocating(dir, "big.pfm", "PF\n4096 4096\n-1.0\n" + std::string(64, '\0'),
                             "truncated PFM file");
  std::string tga(18, '\0');
  tga[2] = 2;                      // uncompressed colour
  tga[12] = 0x00, tga[13] = 0x20;  // width 8192
  tga[14] = 0x00, tga[15] = 0x10;  // height 4096
  tga[16] = 32;                    // BGRA
  refused_without_allocating(dir, "big.tga", tga + std::string(64, '\0'), "truncated TGA file");
  tga[2] = 10;  // RLE: a packet covers at most 128 pixels, so 64 bytes cannot hold 2^25
  refused_without_allocating(dir, "rle.tga", tga + std::string(64, '\0'),
                             "truncated TGA RLE data");
  refused_without_allocating(
      dir, "big.hdr",
      "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4096 +X 4096\n" + std::string(64, '\x7f'),
      "truncated");
}

TEST_CASE("a Radiance file stored bottom-up still reads top row first") {
  // The reader now grows the image row by row in file order and flips at the end.
  ScratchDir dir;
  std::string hdr = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n+Y 2 +X 1\n";
  hdr += std::string("\x80\x00\x00\x81", 4);  // file row 0 (bottom): R = 1
  hdr += std::string("\x00\x80\x00\x81", 4);  // file row 1 (top): G = 1
  write_bytes(dir / "up.hdr", hdr);
  const Image im = read_image(dir / "up.hdr");
  REQUIRE(im.width == 1);
  REQUIRE(im.height == 2);
  CHECK(im.at(0, 0, 1) == 1.0f);
  CHECK(im.at(0, 0, 0) == 0.0f);
  CHECK(im.at(0, 1, 0) == 1.0f);
}

TEST_CASE("number_lines: a line of vertical tabs or form feeds is blank") {
  // Found by fuzz_number_table ("\v\n"): such a line became a NumberLine without numbers,
  // which the directions and intensities readers index as if it had some.
  for (const std::string blank : {"\v", "\f", " \v\f\t\r"}) {
    const auto lines = number_lines(blank + "\n0 0 1\n" + blank, "t.txt");
    REQUIRE(lines.size() == 1);
    CHECK(lines[0].line == 2);
    CHECK(lines[0].values.size() == 3);
  }
  // Only white space: no lights (not one line without numbers).
  CHECK_THROWS_AS(number_lines("\v\f\n", "t.txt"), UserError);
}

TEST_CASE("number_lines: vertical tab and form feed separate numbers") {
  const auto lines = number_lines("1\v2\f3\n", "t.txt");
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].values == std::vector<double>{1, 2, 3});
}

TEST_CASE("strip_count: a count line beyond any size or negative is refused, not converted") {
  // Found by fuzz_number_table: the count was converted to size_t, undefined for these values.
  for (const char* count : {"18446744073709551616", "-3", "100000000000000000000000"}) {
    const auto lines = number_lines(std::string(count) + "\n0 0 1\n", "t.txt");
    CHECK_THROWS_WITH_AS(strip_count(lines, "t.txt", false),
                         doctest::Contains("the count line says"), UserError);
    const auto grey = number_lines(std::string(count) + "\n1\n", "t.txt");
    // With single values allowed, a count that does not match is a first intensity.
    CHECK(strip_count(grey, "t.txt", true).size() == 2);
  }
}

TEST_CASE("the image inputs the fuzzers found keep read_image_info's promise") {
  // Every tests/fuzz/corpus/image_EXT/regress-* file (inputs that once broke a reader), read as
  // input.EXT: read_image either refuses it or gives the size and channels read_image_info
  // said. Found by fuzz_image_tiff: a TIFF saying 1 sample per pixel with RGB photometric
  // read as 1 channel in the header and 3 in the data.
  namespace fs = std::filesystem;
  ScratchDir dir;
  int files = 0;
  for (const auto& folder : fs::directory_iterator(fs::path(RELIGHT_SOURCE_DIR) / "tests/fuzz/corpus")) {
    const std::string target = folder.path().filename().string();
    if (target.rfind("image_", 0) != 0) continue;
    for (const auto& entry : fs::directory_iterator(folder.path())) {
      if (entry.path().filename().string().rfind("regress-", 0) != 0) continue;
      ++files;
      const fs::path copy = dir / ("input." + target.substr(6));
      fs::copy_file(entry.path(), copy, fs::copy_options::overwrite_existing);
      INFO(entry.path().string());
      std::optional<ImageInfo> info;
      try {
        info = read_image_info(copy);
      } catch (const UserError&) {
      }
      try {
        const Image image = read_image(copy);
        REQUIRE(info.has_value());
        CHECK(info->width == image.width);
        CHECK(info->height == image.height);
        CHECK(info->channels == image.channels);
      } catch (const UserError&) {
      }
    }
  }
  CHECK(files > 0);
}

TEST_CASE("an EXR attribute claiming more bytes than the file has is refused, naming it") {
  // Found by fuzz_image_exr: OpenEXR 3.1 allocates an attribute's claimed size (here 1.6 GB
  // in a file of 300 bytes) before reading it; 10 s and gigabytes per such file. In the second
  // file the attribute follows a channel list whose declared size is not the size OpenEXR
  // reads, so the check walks the header as OpenEXR does.
  ScratchDir dir;
  for (const char* file : {"regress-attribute-claims-1.6GB.exr", "regress-chlist-then-huge-attribute.exr"}) {
    INFO(file);
    std::filesystem::copy_file(
        std::filesystem::path(RELIGHT_SOURCE_DIR) / "tests/fuzz/corpus/image_exr" / file,
        dir / "a.exr", std::filesystem::copy_options::overwrite_existing);
    for (const std::string& message : {user_error([&] { read_image(dir / "a.exr"); }),
                                       user_error([&] { read_image_info(dir / "a.exr"); })}) {
      CHECK(message.find("a.exr: corrupt OpenEXR header: attribute '") != std::string::npos);
      CHECK(message.find(" bytes, the file has ") != std::string::npos);
    }
  }
}

TEST_CASE("an EXR data window too large or too wide, or tiles too large, are refused before OpenEXR opens the file") {
  // Found by fuzz_image_exr (timeouts, about 19 s each under ASan): OpenEXR sizes its row
  // buffers by the data window when it opens a file, before reading a pixel. A data window of
  // 16777219 x 65614 pixels in a 249-byte file, and a luminance/chroma file whose data window
  // is 2293764 pixels wide (inside the pixel cap) and its display window 4 x 2.
  ScratchDir dir;
  const auto corpus = std::filesystem::path(RELIGHT_SOURCE_DIR) / "tests/fuzz/corpus/image_exr";
  const std::pair<const char*, const char*> cases[] = {
      {"regress-data-window-1e12-pixels.exr", "OpenEXR dataWindow of 16777219 x 65614 pixels exceeds the limit"},
      // The same window with a declared attribute size of 1526726672 bytes (OpenEXR reads a
      // box2i's 16 bytes whatever the file declares).
      {"regress-data-window-declared-size-wrong.exr", "OpenEXR dataWindow of 16777219 x 65614 pixels exceeds the limit"},
      // A 4 x 2 tiled image whose tiles are 2 x 150929410 pixels: OpenEXR sizes its tile
      // buffers by the tile (1.8 GB, zero-filled under ASan: 13 s).
      {"regress-tile-150929410-rows.exr", "OpenEXR tiles of 2 x 150929410 pixels"},
      {"regress-yc-data-window-2.3M-wide.exr",
       "OpenEXR data window 2293764 pixels wide exceeds the limit of 65536 pixels"}};
  for (const auto& [file, expected] : cases) {
    INFO(file);
    std::ifstream in(corpus / file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(!bytes.empty());
    refused_without_allocating(dir, "a.exr", bytes, expected);
    write_bytes(dir / "b.exr", bytes);
    CHECK(user_error([&] { read_image_info(dir / "b.exr"); }).find(expected) != std::string::npos);
  }
}
