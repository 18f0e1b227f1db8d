// Files built byte by byte in the tests (independent of our writers): PFM byte orders and row
// order, Radiance flat/old-RLE/new-RLE scanlines and header quirks, TGA origins and RLE.
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "io/image_io.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::ScratchDir;
using relight::io::test::user_error;
using relight::io::test::write_bytes;

namespace {

std::string float_bytes(float v, bool big_endian) {
  std::uint32_t u = std::bit_cast<std::uint32_t>(v);
  if (big_endian) u = __builtin_bswap32(u);
  std::string s(4, '\0');
  std::memcpy(s.data(), &u, 4);
  return s;
}

std::string bytes(std::initializer_list<int> values) {
  std::string s;
  for (int v : values) s.push_back(static_cast<char>(v));
  return s;
}

}  // namespace

TEST_CASE("PFM: big- and little-endian files read the same, bottom-up rows become top-first") {
  ScratchDir dir;
  // 2 x 2 RGB; the first row in the file is the BOTTOM row of the image.
  const float bottom[6] = {1, 2, 3, 4, 5, 6};
  const float top[6] = {-7.5f, 8, 9, 10, 11, 1e-3f};
  for (bool big : {true, false}) {
    std::string file = std::string("PF\n2 2\n") + (big ? "1.0" : "-1.0") + "\n";
    for (float v : bottom) file += float_bytes(v, big);
    for (float v : top) file += float_bytes(v, big);
    const auto path = dir / (big ? "be.pfm" : "le.pfm");
    write_bytes(path, file);
    const Image img = read_image(path);
    REQUIRE(img.width == 2);
    REQUIRE(img.height == 2);
    REQUIRE(img.channels == 3);
    for (int i = 0; i < 6; ++i) {
      CHECK(img.data[static_cast<std::size_t>(i)] == top[i]);
      CHECK(img.data[static_cast<std::size_t>(6 + i)] == bottom[i]);
    }
  }
  // Grey 'Pf', a scale other than 1 (not applied), header tokens on one line.
  std::string grey = "Pf 3 1 -0.5\n";
  for (float v : {0.25f, 0.5f, 0.75f}) grey += float_bytes(v, false);
  write_bytes(dir / "g.pfm", grey);
  const Image g = read_image(dir / "g.pfm");
  CHECK(g.channels == 1);
  CHECK(g.data == std::vector<float>{0.25f, 0.5f, 0.75f});
  const ImageInfo info = read_image_info(dir / "g.pfm");
  CHECK(info.width == 3);
  CHECK(info.height == 1);
  CHECK(info.format == "pfm");
  // A NaN in a float file is refused on read, naming the pixel (x from the left, y from the top).
  std::string nan = "Pf\n2 2\n-1\n";
  for (float v : {0.0f, 0.0f, std::nanf(""), 0.0f}) nan += float_bytes(v, false);
  write_bytes(dir / "nan.pfm", nan);
  CHECK(user_error([&] { read_image(dir / "nan.pfm"); }) ==
        (dir / "nan.pfm").string() + ": file holds NaN at pixel (0, 0) channel 0");
}

TEST_CASE("Radiance: flat scanlines, old-style runs, header lines in any order") {
  ScratchDir dir;
  // RGBE (128, 64, 32, 129) = (1, 0.5, 0.25): m * 2^(e - 136).
  const std::string px = bytes({128, 64, 32, 129});
  const std::string zero = bytes({0, 0, 0, 0});
  const std::string two = bytes({128, 128, 128, 130});  // 2, 2, 2
  // 4 x 2 (narrower than 8: always flat), VIEW= before the magic line, pvalue comments.
  const std::string header =
      "VIEW= -vtv -vp 0 0 0\n#?RADIANCE\n# pvalue -r\nEXPOSURE=2.0\n"
      "FORMAT=32-bit_rle_rgbe\nGAMMA=1\n\n-Y 2 +X 4\n";
  write_bytes(dir / "flat.hdr", header + px + zero + two + px + zero + zero + zero + two + "\n\n");
  const Image img = read_image(dir / "flat.hdr");
  REQUIRE(img.width == 4);
  REQUIRE(img.height == 2);
  CHECK(img.at(0, 0, 0) == 1.0f);
  CHECK(img.at(0, 0, 1) == 0.5f);
  CHECK(img.at(0, 0, 2) == 0.25f);
  CHECK(img.at(1, 0, 0) == 0.0f);
  CHECK(img.at(2, 0, 2) == 2.0f);
  CHECK(img.at(3, 1, 0) == 2.0f);
  CHECK(img.at(0, 1, 0) == 0.0f);
  // EXPOSURE is recorded, not applied.
  CHECK(img.attributes.at("hdr:exposure") == "2.0");
  // A 12-wide flat file (wide enough for RLE, but stored flat) with an old-style run:
  // pixel, then (1,1,1,11) repeats it 11 times. '#?RGBE' magic.
  write_bytes(dir / "old.hdr", "#?RGBE\n\n-Y 1 +X 12\n" + px + bytes({1, 1, 1, 11}));
  const Image old = read_image(dir / "old.hdr");
  REQUIRE(old.width == 12);
  for (int x = 0; x < 12; ++x) CHECK(old.at(x, 0, 1) == 0.5f);
  // '+Y H +X W' stores rows bottom-up.
  write_bytes(dir / "up.hdr", "#?RADIANCE\n\n+Y 2 +X 1\n" + px + two);
  const Image up = read_image(dir / "up.hdr");
  CHECK(up.at(0, 0, 0) == 2.0f);
  CHECK(up.at(0, 1, 0) == 1.0f);
  // Transposed orientations are refused clearly.
  write_bytes(dir / "tr.hdr", "#?RADIANCE\n\n+X 1 -Y 2\n" + px + two);
  CHECK(user_error([&] { read_image(dir / "tr.hdr"); }) ==
        (dir / "tr.hdr").string() +
            ": unsupported Radiance orientation '+X 1 -Y 2': only '-Y H +X W' and '+Y H +X W' "
            "are read");
  CHECK(read_image_info(dir / "flat.hdr").channels == 3);
}

TEST_CASE("Radiance: new-style RLE scanline built by hand") {
  ScratchDir dir;
  // 8 x 1: R plane = run of 8 x 128; G plane = literal 8 values; B = two runs; E = run of 129.
  std::string line = bytes({2, 2, 0, 8});
  line += bytes({128 + 8, 128});
  line += bytes({8, 0, 16, 32, 48, 64, 80, 96, 112});
  line += bytes({128 + 4, 32, 128 + 4, 64});
  line += bytes({128 + 8, 129});
  write_bytes(dir / "rle.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 8\n" + line + "x");
  const Image img = read_image(dir / "rle.hdr");  // the trailing byte is accepted
  for (int x = 0; x < 8; ++x) {
    CHECK(img.at(x, 0, 0) == 1.0f);
    CHECK(img.at(x, 0, 1) == static_cast<float>(16 * x) / 128.0f);
    CHECK(img.at(x, 0, 2) == (x < 4 ? 0.25f : 0.5f));
  }
}

namespace {

std::string tga_header(int type, int w, int h, int bits, int descriptor, int id_length = 0) {
  return bytes({id_length, 0, type, 0, 0, 0, 0, 0, 0, 0, 0, 0, w & 0xff, w >> 8, h & 0xff, h >> 8,
                bits, descriptor});
}

}  // namespace

TEST_CASE("TGA: bottom-left origin rows are flipped, top-left kept, BGR becomes RGB") {
  ScratchDir dir;
  // 2 x 2, 24-bit. Stored rows: first stored row is the bottom one for descriptor 0.
  const std::string stored_first = bytes({0, 0, 255, 0, 255, 0});    // red, green (B,G,R order)
  const std::string stored_second = bytes({255, 0, 0, 10, 20, 30});  // blue, (30,20,10)
  write_bytes(dir / "bl.tga", tga_header(2, 2, 2, 24, 0x00) + stored_first + stored_second);
  write_bytes(dir / "tl.tga",
              tga_header(2, 2, 2, 24, 0x20, 3) + "abc" + stored_first + stored_second);
  const Image bl = read_image(dir / "bl.tga");
  const Image tl = read_image(dir / "tl.tga");
  REQUIRE(bl.channels == 3);
  CHECK(bl.at(0, 1, 0) == 1.0f);  // red at the bottom-left
  CHECK(bl.at(1, 1, 1) == 1.0f);  // green at the bottom-right
  CHECK(bl.at(0, 0, 2) == 1.0f);  // blue at the top-left
  CHECK(bl.at(1, 0, 0) * 255.0f == doctest::Approx(30.0));
  CHECK(tl.at(0, 0, 0) == 1.0f);  // red at the top-left
  CHECK(tl.at(0, 1, 2) == 1.0f);  // blue at the bottom-left
  const ImageInfo info = read_image_info(dir / "bl.tga");
  CHECK(info.width == 2);
  CHECK(info.height == 2);
  CHECK(info.channels == 3);
  CHECK(info.format == "tga");
}

TEST_CASE("TGA: RLE colour (type 10, 32-bit) and grey (types 3 and 11)") {
  ScratchDir dir;
  // 3 x 2 RGBA, top-left origin. Packets cross the row boundary: run of 4, raw 2.
  std::string rle = tga_header(10, 3, 2, 32, 0x28);
  rle += bytes({0x80 | 3, 10, 20, 30, 40});
  rle += bytes({0x01, 1, 2, 3, 4, 5, 6, 7, 8});
  write_bytes(dir / "rle.tga", rle);
  const Image img = read_image(dir / "rle.tga");
  REQUIRE(img.channels == 4);
  CHECK(img.at(0, 1, 0) * 255.0f == doctest::Approx(30.0));  // 4th pixel: still the run
  CHECK(img.at(0, 1, 3) * 255.0f == doctest::Approx(40.0));
  CHECK(img.at(2, 1, 0) * 255.0f == doctest::Approx(7.0));
  CHECK(img.at(2, 1, 3) * 255.0f == doctest::Approx(8.0));
  // Grey, bottom-left: the first stored value is the bottom-left pixel.
  write_bytes(dir / "g.tga", tga_header(3, 2, 2, 8, 0) + bytes({0, 51, 102, 255}));
  const Image g = read_image(dir / "g.tga");
  CHECK(g.channels == 1);
  CHECK(g.data == std::vector<float>{102 / 255.0f, 1.0f, 0.0f, 51 / 255.0f});
  write_bytes(dir / "g11.tga", tga_header(11, 4, 1, 8, 0x20) + bytes({0x83, 200}));
  const Image g11 = read_image(dir / "g11.tga");
  for (float v : g11.data) CHECK(v * 255.0f == doctest::Approx(200.0));
  // Colour-mapped files are refused clearly.
  write_bytes(dir / "cm.tga", tga_header(1, 2, 2, 8, 0) + bytes({0, 0, 0, 0}));
  CHECK(user_error([&] { read_image(dir / "cm.tga"); }) ==
        (dir / "cm.tga").string() +
            ": colour-mapped TGA (type 1) is not supported: expected type 2, 3, 10 or 11");
}
