// Camera RAW input (io/raw.h, LibRaw) on a synthetic DNG the test writes itself (io/dng.h):
// a known scene of flat colour patches, mosaicked RGGB with known black and white levels and
// as-shot neutral. Read back, the interior of each patch must give the scene's linear values
// (white balance applied, never gamma-encoded); dcraw, when installed, is the peer.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "io/dng.h"
#include "io/exif.h"
#include "io/image_io.h"
#include "io/raw.h"

namespace fs = std::filesystem;
using namespace relight;

namespace {

constexpr int kPatch = 16, kCols = 4, kRows = 3;

fs::path work_dir() {
  const fs::path d =
      fs::temp_directory_path() / fs::path(temporary_path_beside("relight_raw").filename());
  fs::create_directories(d);
  return d;
}

/// Linear value of patch (i, j), channel c: spread over 0.02 .. 0.95, never a gamma curve.
float patch_value(int i, int j, int c) {
  const int k = j * kCols + i;
  return static_cast<float>(0.02 + 0.93 * std::fmod(0.37 * k + 0.29 * c + 0.11 * k * c, 1.0));
}

Image scene() {
  Image im(kPatch * kCols, kPatch * kRows, 3);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = patch_value(x / kPatch, y / kPatch, c);
  return im;
}

io::DngOptions options() {
  io::DngOptions o;
  o.black = 256;
  o.white = 4095;
  o.as_shot_neutral = {0.5, 1.0, 0.8};
  o.shutter = 1.0 / 60;
  o.aperture = 5.6;
  o.iso = 400;
  o.date_time = "2026:12:17 06:30:00";
  return o;
}

/// Largest |read - expected| over the patch interiors (3 pixels from each patch edge), where
/// the expected value is `scale[c]` times the scene's.
double worst_patch_error(const Image& read, const std::array<double, 3>& scale) {
  double worst = 0;
  for (int j = 0; j < kRows; ++j)
    for (int i = 0; i < kCols; ++i)
      for (int y = j * kPatch + 3; y < (j + 1) * kPatch - 3; ++y)
        for (int x = i * kPatch + 3; x < (i + 1) * kPatch - 3; ++x)
          for (int c = 0; c < 3; ++c) {
            const double want = std::min(1.0, scale[static_cast<std::size_t>(c)] * patch_value(i, j, c));
            worst = std::max(worst, std::abs(read.at(x, y, c) - want));
          }
  return worst;
}

}  // namespace

TEST_CASE("a synthetic DNG reads back linear, white-balanced and demosaiced") {
  const fs::path dir = work_dir();
  const fs::path dng = dir / "scene.dng";
  io::write_dng(dng, scene(), options());
  CHECK(io::is_raw_file(dng));
  CHECK(io::is_raw_file("X.CR2"));
  CHECK_FALSE(io::is_raw_file("x.tif"));

  const io::RawMetadata m = io::read_raw_metadata(dng);
  CHECK(m.width == kPatch * kCols);
  CHECK(m.height == kPatch * kRows);
  CHECK(m.black == doctest::Approx(256));
  CHECK(m.white == doctest::Approx(4095));
  CHECK(m.as_shot[0] == doctest::Approx(2.0).epsilon(1e-3));
  CHECK(m.as_shot[2] == doctest::Approx(1.25).epsilon(1e-3));
  REQUIRE(m.shutter);
  CHECK(*m.shutter == doctest::Approx(1.0 / 60).epsilon(1e-4));
  REQUIRE(m.aperture);
  CHECK(*m.aperture == doctest::Approx(5.6).epsilon(1e-4));
  REQUIRE(m.iso);
  CHECK(*m.iso == doctest::Approx(400));

  // As the camera says: the scene's values (12-bit codes: a step of 2.6e-4, doubled on red).
  const Image read = io::read_image(dng);
  REQUIRE(read.channels == 3);
  REQUIRE(read.width == m.width);
  REQUIRE(read.height == m.height);
  const double as_shot_error = worst_patch_error(read, {1, 1, 1});
  MESSAGE("worst patch error, as-shot white balance: " << as_shot_error);
  CHECK(as_shot_error < 3e-3);
  // A gamma-encoded read would be far off (0.5 would read as 0.73).
  CHECK(worst_patch_error(read, {1, 1, 1}) < 0.1 * std::abs(std::pow(0.5, 1 / 2.2) - 0.5));

  // As the caller says: unit multipliers leave the sensor's colours (scene times neutral).
  io::RawOptions none;
  none.white_balance = std::array<double, 3>{1, 1, 1};
  const double raw_error = worst_patch_error(io::read_raw(dng, none), {0.5, 1.0, 0.8});
  MESSAGE("worst patch error, unit white balance: " << raw_error);
  CHECK(raw_error < 3e-3);

  // The exposure comes from the RAW's metadata through the EXIF reader too.
  const io::ExifExposure e = io::read_exif(dng);
  REQUIRE(e.exposure_time);
  CHECK(*e.exposure_time == doctest::Approx(1.0 / 60).epsilon(1e-4));
  REQUIRE(e.iso);
  CHECK(*e.iso == doctest::Approx(400));
  REQUIRE(e.capture_time);
  fs::remove_all(dir);
}

TEST_CASE("dcraw, a peer, reads the synthetic DNG as we do") {
  if (std::system("command -v dcraw >/dev/null 2>&1") != 0) {
    MESSAGE("dcraw not installed: peer comparison skipped");
    return;
  }
  const fs::path dir = work_dir();
  const fs::path dng = dir / "peer.dng";
  io::write_dng(dng, scene(), options());
  // -4: linear 16-bit, -w: as-shot white balance, -o 1: sRGB primaries, -T: TIFF.
  const std::string cmd = "dcraw -4 -w -o 1 -T '" + dng.string() + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const Image peer = io::read_image(dir / "peer.tiff");
  const Image ours = io::read_image(dng);
  REQUIRE(peer.width == ours.width);
  REQUIRE(peer.height == ours.height);
  const double ours_error = worst_patch_error(ours, {1, 1, 1});
  const double peer_error = worst_patch_error(peer, {1, 1, 1});
  MESSAGE("worst patch error: ours " << ours_error << ", dcraw " << peer_error);
  CHECK(peer_error < 3e-3);
  CHECK(ours_error <= peer_error + 1e-3);
  fs::remove_all(dir);
}

TEST_CASE("a damaged RAW file is a user error naming it") {
  const fs::path dir = work_dir();
  const fs::path bad = dir / "bad.nef";
  {
    std::ofstream(bad) << "II*\0 this is not a raw file";
  }
  CHECK_THROWS_WITH_AS(io::read_image(bad), doctest::Contains("bad.nef"), UserError);
  CHECK_THROWS_WITH_AS(io::read_image_info(bad), doctest::Contains("bad.nef"), UserError);
  CHECK_THROWS_WITH_AS(io::write_dng(dir / "odd.dng", Image(3, 2, 3, 0.5f), {}),
                       doctest::Contains("even width"), UserError);
  fs::remove_all(dir);
}

namespace {

/// Mean of channel c over the interior of `im` (4 pixels from each edge).
double interior_mean(const Image& im, int c) {
  double sum = 0;
  int n = 0;
  for (int y = 4; y < im.height - 4; ++y)
    for (int x = 4; x < im.width - 4; ++x, ++n) sum += im.at(x, y, c);
  return sum / n;
}

}  // namespace

TEST_CASE("RAW white balance: as shot, daylight, none and given multipliers") {
  // A flat scene (R, G, B) = (0.2, 0.25, 0.3); the camera sees it times the as-shot neutral
  // (0.5, 1, 0.8) and daylight white as (0.6, 1, 0.7). The expected ratios are worked out
  // by hand from those numbers (the sensor code is scene x neutral), not from the reader.
  const fs::path dir = work_dir();
  const fs::path dng = dir / "flat.dng";
  const std::array<double, 3> scene_rgb{0.2, 0.25, 0.3}, neutral{0.5, 1.0, 0.8},
      day_neutral{0.6, 1.0, 0.7};
  Image flat(32, 32, 3);
  for (std::size_t i = 0; i < flat.data.size(); ++i)
    flat.data[i] = static_cast<float>(scene_rgb[i % 3]);
  io::DngOptions o = options();
  o.as_shot_neutral = neutral;
  o.daylight_neutral = day_neutral;
  io::write_dng(dng, flat, o);
  const io::RawMetadata m = io::read_raw_metadata(dng);
  CHECK(m.daylight[0] == doctest::Approx(1 / 0.6).epsilon(1e-3));
  CHECK(m.daylight[1] == doctest::Approx(1.0));
  CHECK(m.daylight[2] == doctest::Approx(1 / 0.7).epsilon(1e-3));

  struct Case {
    const char* name;
    io::RawOptions options;
    std::array<double, 3> multipliers;  // applied to the sensor's (scene x neutral) values
  };
  io::RawOptions as_shot, day, none, given;
  day.daylight = true;
  none.white_balance = std::array<double, 3>{1, 1, 1};
  given.white_balance = std::array<double, 3>{4, 2, 6};  // ratios 2 : 1 : 3
  const Case cases[] = {
      {"as_shot", as_shot, {1 / 0.5, 1, 1 / 0.8}},
      {"daylight", day, {1 / 0.6, 1, 1 / 0.7}},
      {"none", none, {1, 1, 1}},
      {"given", given, {2, 1, 3}},
  };
  for (const Case& k : cases) {
    CAPTURE(k.name);
    const Image im = io::read_raw(dng, k.options);
    const std::array<double, 3> used = io::raw_white_balance(m, k.options, dng.string());
    for (int c = 0; c < 3; ++c) {
      const auto cc = static_cast<std::size_t>(c);
      CHECK(used[cc] == doctest::Approx(k.multipliers[cc]).epsilon(1e-3));
      // Channel ratio to green: (scene_c neutral_c mult_c) / (scene_g neutral_g mult_g).
      const double want = scene_rgb[cc] * neutral[cc] * k.multipliers[cc] / (scene_rgb[1] * neutral[1] * k.multipliers[1]);
      CHECK(interior_mean(im, c) / interior_mean(im, 1) == doctest::Approx(want).epsilon(0.01));
    }
  }
  io::RawOptions bad;
  bad.white_balance = std::array<double, 3>{1, 0, 1};
  CHECK_THROWS_WITH_AS(io::read_raw(dng, bad), doctest::Contains("flat.dng"), UserError);
  CHECK_THROWS_WITH_AS(io::raw_white_balance(m, bad, "flat.dng"),
                       doctest::Contains("must be positive"), UserError);
  fs::remove_all(dir);
}
