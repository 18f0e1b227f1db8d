// Writes the seed corpus of the image and array harnesses: one tiny file of each variant the
// project's writers, OpenCV, OpenEXR and exiv2 can make, and hand-built TGA and big-endian PFM
// files, into OUT/<target>/ (image_exr, image_pfm, image_hdr, image_png, image_tga, image_tiff,
// image_jpeg, array_blob). scripts/fuzz runs it before each run; the repository's own images
// (captures/, pipelines/) are added by the script.
//   usage: fuzz_make_seeds OUT
// exiv2 0.27's API hands out std::auto_ptr, deprecated since C++11.
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <ImfRgbaFile.h>
#include <ImfTiledRgbaFile.h>
#include <exiv2/exiv2.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "io/image_io.h"

namespace fs = std::filesystem;
namespace io = relight::io;
using relight::Image;

namespace {

Image ramp(int w, int h, int c, float scale) {
  Image im(w, h, c);
  for (std::size_t i = 0; i < im.data.size(); ++i)
    im.data[i] = scale * static_cast<float>(i % 17) / 16.0f;
  return im;
}

void write_raw(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void exr_seeds(const fs::path& dir) {
  for (int c : {1, 3, 4}) {
    io::write_image(dir / ("float_" + std::to_string(c) + ".exr"), ramp(3, 2, c, 4.0f));
    io::write_image(dir / ("half_" + std::to_string(c) + ".exr"), ramp(3, 2, c, 4.0f),
                    {io::ExrPixelType::half, 16});
  }
  const int w = 4, h = 2;
  std::vector<Imf::Rgba> px(w * h);
  for (int i = 0; i < w * h; ++i) px[i] = Imf::Rgba(0.1f * i, 0.5f, 2.0f, 1.0f);
  const struct { const char* name; Imf::Compression c; } kinds[] = {
      {"none", Imf::NO_COMPRESSION}, {"rle", Imf::RLE_COMPRESSION},
      {"piz", Imf::PIZ_COMPRESSION}, {"pxr24", Imf::PXR24_COMPRESSION},
      {"b44", Imf::B44_COMPRESSION}, {"dwaa", Imf::DWAA_COMPRESSION}};
  for (const auto& k : kinds) {
    Imf::RgbaOutputFile out((dir / (std::string("rgba_") + k.name + ".exr")).c_str(), w, h,
                            Imf::WRITE_RGBA, 1, Imath::V2f(0, 0), 1, Imf::INCREASING_Y, k.c);
    out.setFrameBuffer(px.data(), 1, w);
    out.writePixels(h);
  }
  {
    Imf::RgbaOutputFile out((dir / "yc.exr").c_str(), w, h, Imf::WRITE_YC);
    out.setFrameBuffer(px.data(), 1, w);
    out.writePixels(h);
  }
  {
    Imf::TiledRgbaOutputFile out((dir / "tiled.exr").c_str(), w, h, 2, 2, Imf::ONE_LEVEL,
                                 Imf::ROUND_DOWN, Imf::WRITE_RGB);
    out.setFrameBuffer(px.data(), 1, w);
    out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
  }
}

void pfm_seeds(const fs::path& dir) {
  io::write_image(dir / "grey.pfm", ramp(3, 2, 1, 2.0f));
  io::write_image(dir / "rgb.pfm", ramp(3, 2, 3, 2.0f));
  // Big-endian (positive scale), which the writer never makes.
  std::string text = "PF\n2 1\n1.0\n";
  std::vector<std::uint8_t> bytes(text.begin(), text.end());
  for (int i = 0; i < 6; ++i) {
    const float v = 0.25f * i;
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    for (int s = 24; s >= 0; s -= 8) bytes.push_back(static_cast<std::uint8_t>(u >> s));
  }
  write_raw(dir / "big_endian.pfm", bytes);
}

void hdr_seeds(const fs::path& dir) {
  io::write_image(dir / "flat.hdr", ramp(3, 2, 3, 8.0f));   // too narrow for RLE
  io::write_image(dir / "rle.hdr", ramp(16, 2, 3, 8.0f));   // new-style RLE
}

void png_tiff_seeds(const fs::path& png, const fs::path& tiff) {
  for (int c : {1, 3, 4}) {
    const std::string n = std::to_string(c);
    io::write_image(png / ("png8_" + n + ".png"), ramp(3, 2, c, 1.0f), {io::ExrPixelType::float32, 8});
    io::write_image(png / ("png16_" + n + ".png"), ramp(3, 2, c, 1.0f));
    io::write_image(tiff / ("tiff16_" + n + ".tif"), ramp(3, 2, c, 1.0f));
  }
  std::vector<std::uint8_t> out;
  cv::Mat f(2, 3, CV_32FC3, cv::Scalar(0.5, 1.5, 2.5));
  cv::imencode(".tiff", f, out);
  write_raw(tiff / "float.tif", out);
  cv::Mat b(2, 3, CV_8UC1, cv::Scalar(7));
  cv::imencode(".tiff", b, out);
  write_raw(tiff / "tiff8_1.tif", out);
}

void jpeg_seeds(const fs::path& dir) {
  std::vector<std::uint8_t> out;
  cv::Mat c(8, 8, CV_8UC3, cv::Scalar(10, 100, 200));
  cv::imencode(".jpg", c, out, {cv::IMWRITE_JPEG_QUALITY, 50});
  write_raw(dir / "colour.jpg", out);
  cv::imencode(".jpg", c, out, {cv::IMWRITE_JPEG_PROGRESSIVE, 1});
  write_raw(dir / "progressive.jpg", out);
  cv::Mat g(8, 8, CV_8UC1, cv::Scalar(99));
  cv::imencode(".jpg", g, out);
  write_raw(dir / "grey.jpg", out);
  // With the EXIF exposure data the capture manifest and office-room stages read.
  fs::copy_file(dir / "colour.jpg", dir / "exif.jpg", fs::copy_options::overwrite_existing);
  auto image = Exiv2::ImageFactory::open((dir / "exif.jpg").string());
  image->readMetadata();
  Exiv2::ExifData& exif = image->exifData();
  exif["Exif.Photo.ExposureTime"] = Exiv2::Rational(1, 60);
  exif["Exif.Photo.FNumber"] = Exiv2::Rational(56, 10);
  exif["Exif.Photo.ISOSpeedRatings"] = std::uint16_t{200};
  image->writeMetadata();
}

void tga_seeds(const fs::path& dir) {
  const auto header = [](int type, int bits, int descriptor) {
    std::vector<std::uint8_t> h(18, 0);
    h[2] = static_cast<std::uint8_t>(type);
    h[12] = 3;  // width 3
    h[14] = 2;  // height 2
    h[16] = static_cast<std::uint8_t>(bits);
    h[17] = static_cast<std::uint8_t>(descriptor);
    return h;
  };
  for (int bits : {24, 32}) {
    auto raw = header(2, bits, bits == 32 ? 0x28 : 0x00);
    for (int i = 0; i < 6 * bits / 8; ++i) raw.push_back(static_cast<std::uint8_t>(i * 9));
    write_raw(dir / ("type2_" + std::to_string(bits) + ".tga"), raw);
    auto rle = header(10, bits, 0x10);
    const int bpp = bits / 8;
    rle.push_back(0x82);  // run of 3
    for (int i = 0; i < bpp; ++i) rle.push_back(200);
    rle.push_back(0x02);  // 3 literal pixels
    for (int i = 0; i < 3 * bpp; ++i) rle.push_back(static_cast<std::uint8_t>(i * 20));
    write_raw(dir / ("type10_" + std::to_string(bits) + ".tga"), rle);
  }
  auto grey = header(3, 8, 0x20);
  for (int i = 0; i < 6; ++i) grey.push_back(static_cast<std::uint8_t>(i * 40));
  write_raw(dir / "type3.tga", grey);
  auto grey_rle = header(11, 8, 0);
  for (std::uint8_t b : {0x85, 0x7f}) grey_rle.push_back(b);
  write_raw(dir / "type11.tga", grey_rle);
}

void array_seeds(const fs::path& dir) {
  const std::vector<float> f{0.5f, -1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f};
  io::write_array(dir / "f32_1d.rla", {io::DType::f32, {8}}, f.data());
  io::write_array(dir / "f32_4d.rla", {io::DType::f32, {1, 2, 2, 2}}, f.data());
  std::vector<std::uint16_t> h(f.size());
  io::halves_from_floats(f.data(), h.data(), f.size());
  io::write_array(dir / "f16_2d.rla", {io::DType::f16, {2, 4}}, h.data());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT\n");
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* t : {"image_exr", "image_pfm", "image_hdr", "image_png", "image_tga",
                        "image_tiff", "image_jpeg", "array_blob"})
    fs::create_directories(out / t);
  exr_seeds(out / "image_exr");
  pfm_seeds(out / "image_pfm");
  hdr_seeds(out / "image_hdr");
  png_tiff_seeds(out / "image_png", out / "image_tiff");
  jpeg_seeds(out / "image_jpeg");
  tga_seeds(out / "image_tga");
  array_seeds(out / "array_blob");
  return 0;
}
