// Every image under RELIGHT_SHARED_DATA loads with the size its README gives and finite values;
// known quirks (trailing byte, bottom-left TGA origin) are checked on known features.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/image_io.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;

namespace {

const std::filesystem::path kData = RELIGHT_SHARED_DATA;

bool have_data() {
  if (std::filesystem::is_directory(kData)) return true;
  MESSAGE("skipped: no shared data folder at " << kData.string());
  return false;
}

/// Expected W x H per folder, from ../shared/data/README.md.
std::pair<int, int> expected_size(const std::filesystem::path& relative) {
  const std::string p = relative.generic_string();
  if (p.starts_with("brackets/memorial_debevec/")) return {512, 768};
  if (p.starts_with("envmaps/probulator_ict/")) return {256, 128};
  if (p.starts_with("envmaps/pbrt_v2/")) return {1024, 512};
  if (p.starts_with("envmaps/polyhaven_1k/")) return {1024, 512};
  if (p.starts_with("envmaps/debevec_angular/")) return {640, 640};
  if (p.starts_with("reflectance/uw_psm/")) return {512, 340};
  return {0, 0};
}

float channel_max(const Image& img) { return *std::max_element(img.data.begin(), img.data.end()); }

}  // namespace

TEST_CASE("every image file under the shared data folder loads") {
  if (!have_data()) return;
  const std::vector<std::string> image_ext = {".png", ".hdr",  ".exr", ".tga", ".pfm",
                                              ".tif", ".tiff", ".jpg", ".jpeg"};
  std::map<std::string, int> per_ext;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kData)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (std::find(image_ext.begin(), image_ext.end(), ext) == image_ext.end()) continue;
    const auto relative = std::filesystem::relative(entry.path(), kData);
    CAPTURE(relative.string());
    const auto [w, h] = expected_size(relative);
    const Image img = read_image(entry.path());
    CHECK(img.width == w);
    CHECK(img.height == h);
    CHECK(std::all_of(img.data.begin(), img.data.end(), [](float v) { return std::isfinite(v); }));
    CHECK(*std::min_element(img.data.begin(), img.data.end()) >= 0.0f);
    const ImageInfo info = read_image_info(entry.path());
    CHECK(info.width == img.width);
    CHECK(info.height == img.height);
    CHECK(info.channels == img.channels);
    ++per_ext[ext];
  }
  // README: 16 PNG, 4 + 3 + 1 RGBE, 1 EXR, 52 TGA.
  CHECK(per_ext[".png"] == 16);
  CHECK(per_ext[".hdr"] == 8);
  CHECK(per_ext[".exr"] == 1);
  CHECK(per_ext[".tga"] == 52);
}

TEST_CASE("Radiance decoding agrees with OpenCV's independent RGBE reader on real files") {
  if (!have_data()) return;
  for (const char* file :
       {"envmaps/probulator_ict/grace.hdr", "envmaps/polyhaven_1k/studio_small_03_1k.hdr"}) {
    CAPTURE(file);
    const Image ours = read_image(kData / file);
    const cv::Mat theirs = cv::imread((kData / file).string(), cv::IMREAD_UNCHANGED);
    REQUIRE(theirs.type() == CV_32FC3);
    REQUIRE(theirs.cols == ours.width);
    REQUIRE(theirs.rows == ours.height);
    double worst = 0;
    for (int y = 0; y < ours.height; ++y)
      for (int x = 0; x < ours.width; ++x) {
        const cv::Vec3f bgr = theirs.at<cv::Vec3f>(y, x);
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, std::abs(static_cast<double>(ours.at(x, y, c)) - bgr[2 - c]) /
                                      std::max(1e-6, static_cast<double>(bgr[2 - c])));
      }
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("shared data quirks: peaks, channel order, trailing byte, TGA origin") {
  if (!have_data()) return;
  // Peaks quoted in the README (rounded there): grace 3504, rooitou 69120, beach 13.9, the
  // pbrt grace EXR 18.4.
  CHECK(channel_max(read_image(kData / "envmaps/probulator_ict/grace.hdr")) ==
        doctest::Approx(3504).epsilon(0.01));
  CHECK(channel_max(read_image(kData / "envmaps/polyhaven_1k/rooitou_park_1k.hdr")) ==
        doctest::Approx(69120).epsilon(0.01));
  // beach_probe.hdr has one byte (0x0a) after its last scanline.
  const auto beach = kData / "envmaps/debevec_angular/beach_probe.hdr";
  CHECK(relight::io::test::read_bytes(beach).back() == '\n');
  const Image probe = read_image(beach);
  CHECK(channel_max(probe) == doctest::Approx(13.9).epsilon(0.01));
  CHECK(probe.attributes.at("hdr:exposure") == "          1.0000000000000");
  const Image exr = read_image(kData / "envmaps/pbrt_v2/grace_latlong.exr");
  CHECK(exr.channels == 3);
  CHECK(channel_max(exr) == doctest::Approx(18.4).epsilon(0.01));

  // The memorial border is pure blue (0, 0, 255) per Debevec's README: with RGB order the
  // third channel of a border pixel is 1 and the first is 0. Find one in the shortest exposure.
  const Image memorial = read_image(kData / "brackets/memorial_debevec/memorial0076.png");
  REQUIRE(memorial.channels == 3);
  std::size_t blue = 0, red = 0;
  for (std::size_t i = 0; i < memorial.pixel_count(); ++i) {
    const float* p = memorial.data.data() + 3 * i;
    blue += p[0] == 0.0f && p[1] == 0.0f && p[2] == 1.0f;
    red += p[0] == 1.0f && p[1] == 0.0f && p[2] == 0.0f;
  }
  CHECK(blue > 100u);
  CHECK(red < blue / 10);

  // uw_psm TGAs are bottom-left origin. With the rows flipped, the chrome-ball highlight sits
  // where lights.txt (x right, y up, z toward the viewer) says: the mirror normal of light L is
  // n = (L + v) / |L + v|, v = (0, 0, 1), seen at (cx + r n_x, cy - r n_y) in top-first pixels.
  const auto dir = kData / "reflectance/uw_psm/psmImages";
  const Image mask = read_image(dir / "chrome/chrome.mask.tga");
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask.at(x, y, 0) > 0.5f) sx += x, sy += y, n += 1;
  REQUIRE(n > 1000);
  const double cx = sx / n, cy = sy / n, r = std::sqrt(n / M_PI);
  // The top rows of every mask are background.
  for (const char* object : {"chrome", "gray", "buddha", "cat"}) {
    const Image m = read_image(dir / object / (std::string(object) + ".mask.tga"));
    float top = 0;
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < m.width; ++x) top = std::max(top, m.at(x, y, 0));
    CHECK(top == 0.0f);
  }
  std::ifstream lights(dir / "lights.txt");
  int count = 0;
  lights >> count;
  REQUIRE(count == 12);
  for (int i = 0; i < count; ++i) {
    double lx, ly, lz;
    lights >> lx >> ly >> lz;
    const Image img = read_image(dir / "chrome" / ("chrome." + std::to_string(i) + ".tga"));
    // The brightest pixel inside the ball.
    float best = -1;
    int bx = 0, by = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        if (mask.at(x, y, 0) < 0.5f) continue;
        const float v = img.at(x, y, 0) + img.at(x, y, 1) + img.at(x, y, 2);
        if (v > best) best = v, bx = x, by = y;
      }
    const double hx = lx, hy = ly, hz = lz + 1.0;
    const double len = std::sqrt(hx * hx + hy * hy + hz * hz);
    CAPTURE(i);
    CHECK(std::abs(bx - (cx + r * hx / len)) < 0.1 * r);
    CHECK(std::abs(by - (cy - r * hy / len)) < 0.1 * r);
  }
}
