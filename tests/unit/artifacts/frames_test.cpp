#include "artifacts/frames.h"

#include <doctest/doctest.h>

#include "artifact_test_util.h"

using namespace relight;
using namespace relight::artifacts;
using namespace relight::artifacts::test;

namespace {

/// A frame folder of `n` placeholder frame files (read_frame_set only lists them).
void make_frames(const std::filesystem::path& dir, int n) {
  std::filesystem::create_directories(dir);
  for (int k = 0; k < n; ++k) write_bytes(dir / frame_file_name(k, ".exr"), "x");
}

}  // namespace

TEST_CASE("frames: names are the 4-digit frame index") {
  CHECK(frame_file_name(0, ".exr") == "0000.exr");
  CHECK(frame_file_name(7, ".png") == "0007.png");
  CHECK(frame_file_name(12345, ".exr") == "12345.exr");
}

TEST_CASE("frames: index round trip with and without scales, listing every frame in order") {
  ScratchDir dir;
  make_frames(dir.path(), 3);
  write_frame_set_index(dir.path(), {0.0, 120.0, -240.5});
  CHECK(read_bytes(dir / "frames.json").find("scale") == std::string::npos);
  FrameSet fs = read_frame_set(dir.path());
  CHECK(fs.angles_deg == std::vector<double>{0.0, 120.0, -240.5});
  REQUIRE(fs.files.size() == 3);
  CHECK(fs.files[2] == dir / "0002.exr");
  CHECK(read_frame_scales(dir.path(), 3) == std::vector<double>{1.0, 1.0, 1.0});
  write_frame_set_index(dir.path(), {0.0, 120.0, -240.5}, {1e-30, 1.0, 1e30});
  CHECK(read_frame_scales(dir.path(), 3) == std::vector<double>{1e-30, 1.0, 1e30});
  CHECK(read_frame_set(dir.path()).angles_deg == fs.angles_deg);
}

TEST_CASE("frames: a missing frame, a short index or bad scales give errors naming the file") {
  ScratchDir dir;
  const auto index = dir / "frames.json";
  make_frames(dir.path(), 2);
  CHECK(names_file(user_error([&] { read_frame_set(dir.path()); }), index));
  write_frame_set_index(dir.path(), {0.0, 1.0, 2.0});
  CHECK(user_error([&] { read_frame_set(dir.path()); }) ==
        (dir / "0002.exr").string() + ": frame 2 of 3 is missing");
  write_frame_set_index(dir.path(), {});
  CHECK(user_error([&] { read_frame_set(dir.path()); }) == index.string() + ": no frames");
  write_frame_set_index(dir.path(), {0.0, 1.0}, {1.0, 2.0});
  truncate_to(index, 12);
  CHECK(names_file(user_error([&] { read_frame_set(dir.path()); }), index));
  CHECK(names_file(user_error([&] { read_frame_scales(dir.path(), 2); }), index));
  write_bytes(index, R"({"angles_deg": [0, 1], "scale": [1, 0]})");
  CHECK(user_error([&] { read_frame_scales(dir.path(), 2); }) ==
        index.string() + ": scale of frame 1 must be a finite positive number, found 0");
  write_bytes(index, R"({"angles_deg": [0, 1], "scale": [1]})");
  CHECK(names_file(user_error([&] { read_frame_scales(dir.path(), 2); }), index));
}
