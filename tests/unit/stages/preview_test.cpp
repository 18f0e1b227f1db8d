// Stage preview: the display PNG's size and the statistics, against their definitions.
#include "stages/preview.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <numbers>
#include <random>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"

using namespace relight;
using namespace relight::stages;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("relight_preview_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

StageIO preview_io(const fs::path& dir, const fs::path& image, nlohmann::json params) {
  StageIO io;
  io.params = std::move(params);
  io.inputs["image"] = {image};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  return io;
}

}  // namespace

TEST_CASE("preview size: kept up to max_width, else scaled with the aspect") {
  CHECK(preview_size(100, 50, 512) == std::pair{100, 50});
  CHECK(preview_size(512, 7, 512) == std::pair{512, 7});
  CHECK(preview_size(2048, 1024, 512) == std::pair{512, 256});
  CHECK(preview_size(1000, 333, 100) == std::pair{100, 33});
  CHECK(preview_size(10000, 1, 100) == std::pair{100, 1});  // never 0 rows
}

TEST_CASE("image statistics: per-channel min, max, mean, energy only for a lat-long map") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 4.0f);
  Image im(6, 5, 3);
  for (float& v : im.data) v = u(rng);
  const ImageStats s = image_stats(im);
  CHECK(s.width == 6);
  CHECK(s.height == 5);
  CHECK(s.channels == 3);
  for (int c = 0; c < 3; ++c) {
    double lo = 1e9, hi = -1e9, sum = 0;
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 6; ++x) {
        lo = std::min<double>(lo, im.at(x, y, c));
        hi = std::max<double>(hi, im.at(x, y, c));
        sum += im.at(x, y, c);
      }
    const auto k = static_cast<std::size_t>(c);
    CHECK(s.min[k] == lo);
    CHECK(s.max[k] == hi);
    CHECK(s.mean[k] == doctest::Approx(sum / 30));
  }
  CHECK(s.energy.empty());
  // A constant lat-long map of value v holds v x 4 pi (exact pixel solid angles).
  const ImageStats l = image_stats(Image(16, 8, 3, 0.25f));
  REQUIRE(l.energy.size() == 3);
  for (double e : l.energy) CHECK(e == doctest::Approx(0.25 * 4 * std::numbers::pi));
  CHECK(image_stats_json(l)["latlong"] == true);
  CHECK(image_stats_json(s)["latlong"] == false);
  CHECK_FALSE(image_stats_json(s).contains("energy"));
}

TEST_CASE("run_preview: a reduced PNG and the full image's statistics") {
  const fs::path dir = fresh_dir("run");
  Image env(64, 32, 3, 0.5f);
  env.at(3, 4, 1) = 8.0f;  // a bright pixel the statistics must see, whatever the PNG keeps
  io::write_image(dir / "env.exr", env);
  StageIO io = preview_io(dir, dir / "env.exr", {{"max_width", 16}, {"stops", -1.0}});
  run_preview(io);
  const Image png = io::read_image(io.output("preview.png"));
  CHECK(png.width == 16);
  CHECK(png.height == 8);
  const auto j = nlohmann::json::parse(read_file_text(io.output("stats.json")));
  CHECK(j["width"] == 64);
  CHECK(j["height"] == 32);
  CHECK(j["max"][1].get<double>() == 8.0);
  CHECK(j["min"][1].get<double>() == 0.5);
  CHECK(j["latlong"] == true);
  CHECK(j["energy"].size() == 3);
  // A brighter exposure gives a brighter preview (0.5 x 2^-1 is below the clamp).
  StageIO bright = preview_io(dir / "b", dir / "env.exr", {{"max_width", 16}, {"stops", 0.0}});
  run_preview(bright);
  const Image png_b = io::read_image(bright.output("preview.png"));
  CHECK(png_b.at(10, 6, 0) > png.at(10, 6, 0));
}

TEST_CASE("run_preview: bad params name the kind and key") {
  const fs::path dir = fresh_dir("bad");
  io::write_image(dir / "im.exr", Image(4, 4, 3, 1.0f));
  StageIO io = preview_io(dir, dir / "im.exr", {{"max_width", 4}});
  CHECK_THROWS_WITH_AS(run_preview(io), "preview: 'max_width' must be in [8, 16384], found 4",
                       UserError);
  io.params = {{"max_widht", 64}};
  CHECK_THROWS_WITH_AS(run_preview(io), doctest::Contains("did you mean 'max_width'"), UserError);
}
