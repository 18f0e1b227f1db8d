// A truncated and a corrupt file of each format give a UserError naming the file and what is
// wrong; never a crash, never a partial image.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/image_io.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::pattern;
using relight::io::test::read_bytes;
using relight::io::test::ScratchDir;
using relight::io::test::user_error;
using relight::io::test::write_bytes;

namespace {

/// Writes `bytes` to dir/name and returns the message read_image throws for it.
std::string read_error(const ScratchDir& dir, const std::string& name, const std::string& bytes) {
  write_bytes(dir / name, bytes);
  return user_error([&] { read_image(dir / name); });
}

std::string info_error(const ScratchDir& dir, const std::string& name, const std::string& bytes) {
  write_bytes(dir / name, bytes);
  return user_error([&] { read_image_info(dir / name); });
}

}  // namespace

TEST_CASE("missing, empty and unknown files") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  CHECK(user_error([&] { read_image(dir / "none.png"); }) == base + "none.png: no such file");
  CHECK(user_error([&] { read_image_info(dir / "none.png"); }) == base + "none.png: no such file");
  CHECK(read_error(dir, "empty.exr", "") == base + "empty.exr: empty file, expected an image");
  CHECK(read_error(dir, "page.png", "<html>") ==
        base +
            "page.png: not a supported image file (expected OpenEXR, PFM, Radiance HDR, PNG, "
            "TIFF, JPEG or TGA; the file starts with bytes 3c 68 74 6d)");
  CHECK(user_error([&] { read_image(dir.path()); }) ==
        dir.path().string() + ": is a folder, expected an image file");
}

TEST_CASE("EXR: truncated and corrupt") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  // A smooth image, so that ZIP really compresses it (OpenEXR stores incompressible chunks raw,
  // and a flipped byte in raw float data is just another valid value).
  Image img(32, 32, 3);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<float>(i % 97) / 97;
  write_image(dir / "ok.exr", img);
  const std::string good = read_bytes(dir / "ok.exr");
  // The last chunk (599 bytes) loses its last 100 bytes.
  CHECK(read_error(dir, "cut.exr", good.substr(0, good.size() - 100)) ==
        base + "cut.exr: cannot read OpenEXR file: Error reading pixel data from image file \"" +
            base + "cut.exr\". Early end of file: read 499 out of 599 requested bytes.");
  // The header alone, cut in the middle of the attributes: read_image_info fails too.
  CHECK(info_error(dir, "head.exr", good.substr(0, 40)) ==
        base + "head.exr: cannot read OpenEXR file: Cannot read image file \"" + base +
            "head.exr\". Early end of file: read 2 out of 4 requested bytes.");
  // A corrupt compressed block.
  std::string bad = good;
  for (std::size_t i = bad.size() - 60; i < bad.size() - 40; ++i) bad[i] = '\x55';
  CHECK(read_error(dir, "zip.exr", bad) ==
        base + "zip.exr: cannot read OpenEXR file: Error reading pixel data from image file \"" +
            base + "zip.exr\". Data decompression (zlib) failed.");
  // A flipped header byte: the lineOrder attribute's value.
  bad = good;
  const std::size_t line_order = good.find("lineOrder");
  REQUIRE(line_order != std::string::npos);
  bad[line_order + 24] = '\x07';  // name, type "lineOrder\0", size (4), then the value byte
  CHECK(info_error(dir, "order.exr", bad) ==
        base + "order.exr: cannot read OpenEXR file: Cannot read image file \"" + base +
            "order.exr\". Invalid line order in image header.");
}

TEST_CASE("PFM: truncated and corrupt") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  write_image(dir / "ok.pfm", pattern(4, 3, 3));
  const std::string good = read_bytes(dir / "ok.pfm");  // "PF\n4 3\n-1.0\n" + 144 bytes
  CHECK(read_error(dir, "cut.pfm", good.substr(0, good.size() - 44)) ==
        base +
            "cut.pfm: truncated PFM file: 4 x 3 x 3 floats need 144 bytes of pixel data, "
            "found 100");
  std::string bad = good;
  bad[3] = 'x';
  CHECK(read_error(dir, "bad.pfm", bad) ==
        base + "bad.pfm: corrupt PFM header: expected the width as an integer, found 'x'");
  CHECK(info_error(dir, "bad2.pfm", "PF\n4 3\n0\n") ==
        base +
            "bad2.pfm: corrupt PFM header: expected a non-zero scale (negative for "
            "little-endian), found '0'");
}

TEST_CASE("Radiance HDR: truncated and corrupt") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  write_image(dir / "ok.hdr", pattern(16, 128, 3, 0.0f, 10.0f));
  const std::string good = read_bytes(dir / "ok.hdr");
  // Each scanline of 16 random pixels is 4 + 4 x (1 + 16) = 72 bytes, so cutting after 16.5
  // scanlines leaves scanline 17 incomplete.
  const std::size_t data = good.find("+X 16\n") + 6;
  CHECK(read_error(dir, "cut.hdr", good.substr(0, data + 16 * 72 + 36)) ==
        base + "cut.hdr: truncated RLE scanline 17 of 128");
  std::string bad = good;
  bad[data + 2] = 0;  // scanline width 0x0010 -> 0x0000 ... becomes a run count
  bad[data + 3] = 9;  // width 9 instead of 16
  CHECK(read_error(dir, "bad.hdr", bad) ==
        base + "bad.hdr: corrupt RLE scanline 1 of 128: its width is 9, expected 16");
  CHECK(info_error(dir, "nohead.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n") ==
        base + "nohead.hdr: truncated Radiance header: no empty line before the resolution line");
  CHECK(info_error(dir, "res.hdr", "#?RADIANCE\n\n-Y x +X 3\n") ==
        base +
            "res.hdr: corrupt Radiance resolution line '-Y x +X 3': expected '-Y <height> +X "
            "<width>'");
  CHECK(info_error(dir, "xyz.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n") ==
        base +
            "xyz.hdr: unsupported Radiance pixel format '32-bit_rle_xyze': only "
            "32-bit_rle_rgbe is read");
}

TEST_CASE("PNG: truncated and corrupt") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  write_image(dir / "ok.png", pattern(16, 16, 3), {.png_bit_depth = 8});
  const std::string good = read_bytes(dir / "ok.png");
  // Losing only the IEND chunk: libpng would still decode all rows.
  CHECK(read_error(dir, "noend.png", good.substr(0, good.size() - 12)) ==
        base + fmt::format("noend.png: truncated PNG file: it ends at byte {} without an IEND "
                           "chunk",
                           good.size() - 12));
  const std::string cut = read_error(dir, "cut.png", good.substr(0, good.size() - 100));
  CHECK(cut == base + fmt::format("cut.png: truncated PNG file: chunk 'IDAT' at byte 33 needs {} "
                                  "bytes, the file ends at {}",
                                  good.size() - 33 - 12, good.size() - 100));
  std::string bad = good;
  bad[18] = static_cast<char>(bad[18] ^ 0x01);  // width byte inside IHDR
  CHECK(read_error(dir, "bad.png", bad) ==
        base + "bad.png: corrupt PNG file: CRC mismatch in chunk 'IHDR' at byte 8");
  CHECK(info_error(dir, "bad2.png", bad) ==
        base + "bad2.png: corrupt PNG file: CRC mismatch in chunk 'IHDR' at byte 8");
}

TEST_CASE("JPEG: reads (RGB order), truncated and corrupt") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  cv::Mat bgr(16, 24, CV_8UC3, cv::Scalar(0, 0, 255));  // OpenCV BGR: pure red
  cv::Mat noise(16, 24, CV_8UC3);
  cv::randu(noise, 0, 40);
  bgr -= noise;  // noise makes the scan data long enough to cut into
  std::vector<std::uint8_t> buf;
  REQUIRE(cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, 95}));
  const std::string good(buf.begin(), buf.end());
  write_bytes(dir / "ok.jpg", good);
  const Image img = read_image(dir / "ok.jpg");
  REQUIRE(img.width == 24);
  REQUIRE(img.height == 16);
  REQUIRE(img.channels == 3);
  CHECK(img.at(5, 5, 0) > 0.9f);
  CHECK(img.at(5, 5, 2) < 0.1f);
  const ImageInfo info = read_image_info(dir / "ok.jpg");
  CHECK(info.width == 24);
  CHECK(info.height == 16);
  CHECK(info.channels == 3);
  CHECK(info.format == "jpeg");
  cv::Mat grey(8, 8, CV_8UC1, cv::Scalar(128));
  REQUIRE(cv::imwrite((dir / "grey.jpg").string(), grey));
  CHECK(read_image(dir / "grey.jpg").channels == 1);
  CHECK(read_image_info(dir / "grey.jpg").channels == 1);
  CHECK(read_image(dir / "grey.jpg").at(3, 3, 0) * 255.0f == doctest::Approx(128.0).epsilon(0.02));
  CHECK(read_error(dir, "cut.jpg", good.substr(0, good.size() - 40)) ==
        base + "cut.jpg: truncated JPEG file: the scan data ends without an end-of-image marker");
  std::string bad = good;
  const std::size_t sof = good.find("\xff\xc0");
  REQUIRE(sof != std::string::npos);
  bad[sof] = 'x';  // the frame header's marker byte
  CHECK(read_error(dir, "bad.jpg", bad) ==
        base + fmt::format("bad.jpg: corrupt JPEG file: expected a marker at byte {}, found 0x78",
                           sof));
  bad = good;
  bad[sof + 5] = 0;  // height 0 (the height would come in a DNL segment: unsupported)
  bad[sof + 6] = 0;
  CHECK(info_error(dir, "dnl.jpg", bad) ==
        base + "dnl.jpg: unsupported JPEG: the height is given after the scan (DNL)");
}

TEST_CASE("TIFF: truncated and corrupt") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  write_image(dir / "ok.tif", pattern(64, 64, 3));
  const std::string good = read_bytes(dir / "ok.tif");
  const std::string cut = read_error(dir, "cut.tif", good.substr(0, good.size() / 2));
  CHECK(cut.rfind(base + "cut.tif: truncated TIFF file: ", 0) == 0);
  // The IFD offset pointing past the end of the file.
  std::string bad = good;
  bad[4] = bad[5] = bad[6] = '\x7f';
  bad[7] = 0;
  CHECK(read_error(dir, "bad.tif", bad) ==
        base + fmt::format("bad.tif: truncated TIFF file: a directory entry points to byte {}, "
                           "the file has {}",
                           0x7f7f7f + 2, good.size()));
}

TEST_CASE("TGA: truncated and corrupt") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  std::string tga = std::string("\0\0\x02\0\0\0\0\0\0\0\0\0\x04\0\x02\0\x18\0", 18);
  tga += std::string(4 * 2 * 3, '\x40');
  write_bytes(dir / "ok.tga", tga);
  CHECK(read_image(dir / "ok.tga").width == 4);
  CHECK(read_error(dir, "cut.tga", tga.substr(0, tga.size() - 1)) ==
        base + "cut.tga: truncated TGA file: 4 x 2 pixels need 24 bytes of pixel data, found 23");
  CHECK(read_error(dir, "head.tga", tga.substr(0, 10)) ==
        base + "head.tga: truncated TGA file: 10 bytes, the header needs 18");
  std::string bad = tga;
  bad[2] = 7;
  CHECK(read_error(dir, "bad.tga", bad) ==
        base + "bad.tga: corrupt or unsupported TGA header: image type 7, expected 2, 3, 10 or 11");
  bad = tga;
  bad[16] = 16;
  CHECK(info_error(dir, "bits.tga", bad) ==
        base + "bits.tga: unsupported TGA pixel size 16 bits for type 2: expected 24 or 32");
  std::string rle = std::string("\0\0\x0a\0\0\0\0\0\0\0\0\0\x04\0\x02\0\x18\0", 18);
  rle += std::string("\x83\x01\x02\x03\x02", 5);  // run of 4, then a raw packet of 3 cut short
  CHECK(read_error(dir, "rle.tga", rle) ==
        base + "rle.tga: truncated TGA RLE data at pixel 4 of 8");
}
