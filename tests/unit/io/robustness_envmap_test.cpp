// Messy env map files (what users give as render.envmaps), read the one way the stages read
// them: io::read_envmap. Grey and RGBA maps become RGB, LDR pictures are decoded as sRGB,
// negative samples become 0, NaN is refused naming the pixel; plus the OpenEXR display window
// and the light-table grammar shared by validate and the light_directions stage.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>

#include <cmath>
#include <limits>
#include <string>

#include "io/envmap.h"
#include "io/image_io.h"
#include "io/number_table.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::ScratchDir;
using relight::io::test::user_error;
using relight::io::test::write_bytes;

namespace {

// The sRGB decoding curve, written out independently of io.
double srgb_to_linear(double e) {
  return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

// A W x H x C EXR written through OpenEXR with the given data and display windows.
void write_windowed_exr(const std::filesystem::path& path, const Imath::Box2i& display,
                        const Imath::Box2i& data, float value_base) {
  Imf::Header header(display, data);
  const int w = data.max.x - data.min.x + 1, h = data.max.y - data.min.y + 1;
  std::vector<float> px(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        px[(static_cast<std::size_t>(y) * w + x) * 3 + c] = value_base + 10.0f * x + y + 0.1f * c;
  Imf::FrameBuffer fb;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
    fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, px.data() + c, data, 3 * sizeof(float),
                                         3 * sizeof(float) * static_cast<std::size_t>(w)));
  }
  Imf::OutputFile out(path.c_str(), header);
  out.setFrameBuffer(fb);
  out.writePixels(h);
}

}  // namespace

TEST_CASE("read_envmap: a grey map becomes RGB, an RGBA map loses its alpha, values unchanged") {
  ScratchDir dir;
  Image grey(8, 4, 1);
  for (std::size_t i = 0; i < grey.data.size(); ++i) grey.data[i] = 0.25f * static_cast<float>(i);
  write_image(dir / "grey.exr", grey);
  EnvMapFixes f;
  const Image g = read_envmap(dir / "grey.exr", &f);
  CHECK(f.source_channels == 1);
  CHECK_FALSE(f.srgb_decoded);
  REQUIRE(g.channels == 3);
  for (std::size_t q = 0; q < grey.pixel_count(); ++q)
    for (int c = 0; c < 3; ++c) CHECK(g.data[q * 3 + c] == grey.data[q]);

  Image rgba(8, 4, 4);
  for (std::size_t i = 0; i < rgba.data.size(); ++i) rgba.data[i] = 1.5f + static_cast<float>(i);
  write_image(dir / "rgba.exr", rgba);
  const Image r = read_envmap(dir / "rgba.exr", &f);
  CHECK(f.source_channels == 4);
  REQUIRE(r.channels == 3);
  for (std::size_t q = 0; q < rgba.pixel_count(); ++q)
    for (int c = 0; c < 3; ++c) CHECK(r.data[q * 3 + c] == rgba.data[q * 4 + c]);
}

TEST_CASE("read_envmap: an 8-bit PNG is an sRGB picture, decoded to linear, EXR is not touched") {
  ScratchDir dir;
  Image img(4, 2, 3);
  const int codes[4] = {0, 10, 128, 255};
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<float>(codes[x]) / 255.0f;
  WriteOptions o;
  o.png_bit_depth = 8;
  write_image(dir / "ldr.png", img, o);
  write_image(dir / "hdr.exr", img);
  EnvMapFixes f;
  const Image ldr = read_envmap(dir / "ldr.png", &f);
  CHECK(f.srgb_decoded);
  for (int x = 0; x < 4; ++x)
    CHECK(ldr.at(x, 1, 2) == doctest::Approx(srgb_to_linear(codes[x] / 255.0)).epsilon(1e-5));
  CHECK(ldr.at(2, 0, 0) == doctest::Approx(0.2158605).epsilon(1e-5));  // code 128
  const Image hdr = read_envmap(dir / "hdr.exr", &f);
  CHECK_FALSE(f.srgb_decoded);
  CHECK(hdr.at(2, 0, 0) == doctest::Approx(128.0 / 255.0).epsilon(1e-6));
  // validate/run warn about the PNG (from its header), not about the EXR.
  const auto w = envmap_header_warning(dir / "ldr.png");
  REQUIRE(w.has_value());
  CHECK(w->find("ldr.png") != std::string::npos);
  CHECK(w->find("sRGB") != std::string::npos);
  CHECK_FALSE(envmap_header_warning(dir / "hdr.exr").has_value());
  // A 16-bit TIFF is an integer picture too; a float PFM is not.
  write_image(dir / "ldr16.tif", img);
  CHECK(is_integer_image(dir / "ldr16.tif"));
  write_image(dir / "hdr.pfm", img);
  CHECK_FALSE(is_integer_image(dir / "hdr.pfm"));
}

TEST_CASE("read_envmap: negative samples become 0 (counted), positive ones stay") {
  ScratchDir dir;
  Image img(8, 4, 3, 2.0f);
  img.at(1, 1, 0) = -0.5f;
  img.at(3, 2, 2) = -1e-4f;
  write_image(dir / "neg.pfm", img);
  EnvMapFixes f;
  const Image m = read_envmap(dir / "neg.pfm", &f);
  CHECK(f.negative == 2);
  CHECK(f.most_negative == -0.5f);
  for (float v : m.data) CHECK(v >= 0.0f);
  CHECK(m.at(1, 1, 0) == 0.0f);
  CHECK(m.at(1, 1, 1) == 2.0f);
  CHECK(m.at(3, 2, 2) == 0.0f);
}

TEST_CASE("read_envmap: NaN or Inf is refused, naming the file and the pixel") {
  ScratchDir dir;
  // Written byte by byte: our writer refuses NaN.
  std::string pfm = "PF\n2 1\n-1.0\n";
  const float v[6] = {1.0f, std::numeric_limits<float>::quiet_NaN(), 1.0f, 1.0f, 1.0f, 1.0f};
  pfm.append(reinterpret_cast<const char*>(v), sizeof v);
  write_bytes(dir / "nan.pfm", pfm);
  const std::string e = user_error([&] { read_envmap(dir / "nan.pfm"); });
  CHECK(e.find("nan.pfm") != std::string::npos);
  CHECK(e.find("NaN at pixel (0, 0) channel 1") != std::string::npos);
}

TEST_CASE("envmap_size_hint: a square image is named a light probe with the command to unwrap it") {
  CHECK(
      envmap_size_hint("beach_probe.hdr", 640, 640).find("probe beach_probe.hdr --from angular") !=
      std::string::npos);
  CHECK(envmap_size_hint("odd.exr", 100, 64).empty());
}

TEST_CASE("OpenEXR: a data window smaller than the display window is placed in it, 0 around") {
  ScratchDir dir;
  const Imath::Box2i display({0, 0}, {7, 3});  // 8 x 4
  const Imath::Box2i data({2, 1}, {4, 2});     // 3 x 2 inside it
  write_windowed_exr(dir / "crop.exr", display, data, 100.0f);
  const ImageInfo info = read_image_info(dir / "crop.exr");
  CHECK(info.width == 8);
  CHECK(info.height == 4);
  const Image img = read_image(dir / "crop.exr");
  REQUIRE(img.width == 8);
  REQUIRE(img.height == 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      const bool inside = x >= 2 && x <= 4 && y >= 1 && y <= 2;
      const float want =
          inside ? 100.0f + 10.0f * static_cast<float>(x - 2) + static_cast<float>(y - 1) + 0.1f
                 : 0.0f;
      CHECK(img.at(x, y, 1) == doctest::Approx(want));
    }
  // Overscan: a data window larger than the display window is cropped to it.
  const Imath::Box2i big({-1, -1}, {8, 4});
  write_windowed_exr(dir / "overscan.exr", display, big, 0.0f);
  const Image o = read_image(dir / "overscan.exr");
  REQUIRE(o.width == 8);
  REQUIRE(o.height == 4);
  CHECK(o.at(0, 0, 0) == doctest::Approx(10.0f + 1.0f));  // data pixel (1, 1)
  // Every displayed pixel of overscan and of data windows crossing the display window's edges
  // (rows and columns on either side are not kept), and one beside it (nothing displayed).
  const Imath::Box2i crossing[] = {big, {{-3, 2}, {5, 9}}, {{4, -6}, {12, 1}}, {{9, 0}, {12, 3}}};
  for (const Imath::Box2i& data_window : crossing) {
    write_windowed_exr(dir / "cross.exr", display, data_window, 1.0f);
    const Image c = read_image(dir / "cross.exr");
    REQUIRE(c.width == 8);
    REQUIRE(c.height == 4);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 8; ++x)
        for (int ch = 0; ch < 3; ++ch) {
          const bool inside = x >= data_window.min.x && x <= data_window.max.x &&
                              y >= data_window.min.y && y <= data_window.max.y;
          const float want = inside ? 1.0f + 10.0f * static_cast<float>(x - data_window.min.x) +
                                          static_cast<float>(y - data_window.min.y) + 0.1f * ch
                                    : 0.0f;
          CHECK(c.at(x, y, ch) == doctest::Approx(want));
        }
  }
  // The widest data window read (65536 pixels, OpenEXR's row buffers are that wide), and one
  // pixel wider, refused naming the limit.
  write_windowed_exr(dir / "wide.exr", display, {{-30000, 0}, {35535, 3}}, 0.0f);
  const Image wide = read_image(dir / "wide.exr");
  CHECK(wide.at(5, 2, 2) == doctest::Approx(10.0f * 30005 + 2 + 0.2f));
  write_windowed_exr(dir / "wider.exr", display, {{-30000, 0}, {35536, 0}}, 0.0f);
  CHECK(user_error([&] { read_image(dir / "wider.exr"); })
            .find("wider.exr: OpenEXR data window 65537 pixels wide exceeds the limit of 65536") !=
        std::string::npos);
  // Equal windows with an offset origin: unchanged.
  const Imath::Box2i shifted({10, 5}, {17, 8});
  write_windowed_exr(dir / "shifted.exr", shifted, shifted, 0.0f);
  const Image s = read_image(dir / "shifted.exr");
  CHECK(s.width == 8);
  CHECK(s.at(3, 2, 0) == doctest::Approx(32.0f));
}

TEST_CASE("OpenEXR: rows and tiles OpenEXR would buffer beyond the limits are refused, named") {
  // OpenEXR allocates a chunk of rows (or a whole tile) of every channel when it opens a file.
  ScratchDir dir;
  auto write = [&](const std::filesystem::path& path, int w, int h, int channels, int tile) {
    Imf::Header header(w, h);
    std::vector<float> px(static_cast<std::size_t>(w) * h * channels, 0.5f);
    Imf::FrameBuffer fb;
    for (int c = 0; c < channels; ++c) {
      static const char* const rgb[3] = {"R", "G", "B"};
      std::string n = "c";
      n += std::to_string(c);
      if (channels == 3) n = rgb[c];
      header.channels().insert(n, Imf::Channel(Imf::FLOAT));
      fb.insert(n, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data() + c),
                              sizeof(float) * channels, sizeof(float) * channels * w));
    }
    if (tile > 0) {
      header.setTileDescription(Imf::TileDescription(tile, tile, Imf::ONE_LEVEL));
      Imf::TiledOutputFile out(path.c_str(), header);
      out.setFrameBuffer(fb);
      out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
    } else {
      Imf::OutputFile out(path.c_str(), header);
      out.setFrameBuffer(fb);
      out.writePixels(h);
    }
  };
  // 21846 pixels of 12 float channels: 1048608 bytes a row, 32 over the limit of 1 MiB.
  write(dir / "rows.exr", 21846, 1, 12, 0);
  CHECK(user_error([&] { read_image(dir / "rows.exr"); })
            .find("rows.exr: OpenEXR rows of 1048608 bytes (21846 pixels x 48 bytes of channels) "
                  "exceed the limit of 1048576 bytes") != std::string::npos);
  // 4096 x 4096 tiles of RGB float on a 4 x 2 image: 201 MB a tile.
  write(dir / "big_tiles.exr", 4, 2, 3, 4096);
  CHECK(user_error([&] { read_image_info(dir / "big_tiles.exr"); })
            .find("big_tiles.exr: OpenEXR tiles of 4096 x 4096 pixels (12 bytes of channels a "
                  "pixel) exceed the limit of 67108864 bytes a tile") != std::string::npos);
  // Ordinary tiles read, and so do 2048 x 2048 ones (48 MiB of RGB float).
  for (int tile : {16, 2048}) {
    write(dir / "tiles.exr", 40, 20, 3, tile);
    const Image t = read_image(dir / "tiles.exr");
    REQUIRE(t.width == 40);
    CHECK(t.at(39, 19, 2) == 0.5f);
  }
}

TEST_CASE("light tables: comments, blank lines, CRLF, commas, a BOM and the optional count line") {
  const std::string text =
      "\xEF\xBB\xBF# lights, x y z\r\n\r\n2\r\n0.1, 0.2, 0.97\r\n\t0 1 0  # not a comment "
      "here?\r\n";
  // '#' starts a comment only at the start of a line: a trailing one is a bad number.
  CHECK(user_error([&] { number_lines(text, "l.txt"); }).find("l.txt:5: expected numbers") !=
        std::string::npos);
  const std::string ok =
      "\xEF\xBB\xBF# lights, x y z\r\n\r\n2\r\n0.1, 0.2, 0.97\r\n\t0 1 0\r\n\r\n# end\r\n";
  auto lines = strip_count(number_lines(ok, "l.txt"), "l.txt", false);
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].line == 4);
  CHECK(lines[0].values == std::vector<double>{0.1, 0.2, 0.97});
  CHECK(lines[1].values == std::vector<double>{0, 1, 0});
  // Without a count line the lines are the lights.
  CHECK(strip_count(number_lines("0 0 1\n1 0 0\n", "n.txt"), "n.txt", false).size() == 2);
  // A count that disagrees names the line.
  CHECK(user_error([&] {
          strip_count(number_lines("3\n0 0 1\n", "c.txt"), "c.txt", false);
        }).find("c.txt:1: the count line says 3 lights, but 1 follow") != std::string::npos);
  // Intensities "1 / 0.5 0.5 0.6": a count line, unless the capture has two lights (then a grey
  // intensity 1 and an RGB one).
  const auto mixed = number_lines("1\n0.5 0.5 0.6\n", "i.txt");
  CHECK(strip_count(mixed, "i.txt", true).size() == 1);
  REQUIRE(strip_count(mixed, "i.txt", true, 2).size() == 2);
  CHECK(strip_count(mixed, "i.txt", true, 2)[0].values == std::vector<double>{1});
  CHECK(user_error([&] {
          number_lines("# only a comment\n\n", "e.txt");
        }).find("e.txt: no lights found") != std::string::npos);
}
