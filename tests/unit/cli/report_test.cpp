// report.html pieces: base64 and the stored-deflate PNG writer against independent decoders (RFC
// 4648 vectors, io::read_image), and render_run_report on a hand-made run (run.json + cache
// objects): a corrupt or missing image becomes a placeholder, every <img> is a PNG data URI,
// nothing points outside the page, a failed node is named.
#include "cli/report.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "base/files.h"
#include "cli/report_encode.h"
#include "core/graph.h"
#include "io/image_io.h"

namespace fs = std::filesystem;
using namespace relight;
using nlohmann::json;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("relight-report-test-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

cli::Rgb8 pattern(int w, int h) {
  cli::Rgb8 im;
  im.width = w;
  im.height = h;
  im.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        im.px(x, y)[c] = static_cast<std::uint8_t>((x * 7 + y * 13 + c * 101) % 256);
  return im;
}

void check_round_trip(int w, int h, const fs::path& dir) {
  const cli::Rgb8 im = pattern(w, h);
  const fs::path p = dir / "t.png";
  write_file_atomic(p, cli::png_bytes(im));
  const Image back = io::read_image(p);
  REQUIRE(back.width == w);
  REQUIRE(back.height == h);
  REQUIRE(back.channels == 3);
  int wrong = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        if (static_cast<int>(back.at(x, y, c) * 255.0f + 0.5f) != im.px(x, y)[c]) ++wrong;
  CHECK(wrong == 0);
}

}  // namespace

TEST_CASE("report: base64 matches the RFC 4648 test vectors") {
  CHECK(cli::base64("") == "");
  CHECK(cli::base64("f") == "Zg==");
  CHECK(cli::base64("fo") == "Zm8=");
  CHECK(cli::base64("foo") == "Zm9v");
  CHECK(cli::base64("foob") == "Zm9vYg==");
  CHECK(cli::base64("fooba") == "Zm9vYmE=");
  CHECK(cli::base64("foobar") == "Zm9vYmFy");
  CHECK(cli::base64(std::string("\xff\x00\xfe", 3)) == "/wD+");
}

TEST_CASE("report: the PNG writer round-trips through the io decoder (one and many blocks)") {
  TempDir t;
  check_round_trip(1, 1, t.path);
  check_round_trip(5, 3, t.path);
  check_round_trip(300, 120, t.path);  // 108120 raw bytes: two stored deflate blocks
}

TEST_CASE("report: down-scaling keeps the box mean and the aspect") {
  cli::Rgb8 im;
  im.width = 4;
  im.height = 2;
  im.rgb = {0, 0, 0, 100, 100, 100, 10, 20, 30, 10, 20, 30,
            0, 0, 0, 100, 100, 100, 10, 20, 30, 10, 20, 30};
  const cli::Rgb8 s = cli::downscale(im, 2, 2);
  REQUIRE(s.width == 2);
  REQUIRE(s.height == 1);
  CHECK(s.px(0, 0)[0] == 50);
  CHECK(s.px(1, 0)[2] == 30);
}

TEST_CASE("report: corrupt and missing images become placeholders; a failed node is named") {
  TempDir t;
  const fs::path out = t.path / "out", cache = t.path / "cache", obj = cache / "objects";
  fs::create_directories(out);
  fs::create_directories(obj / "framesobj");
  // A 16x8 env map, cells in two halves, one good and one corrupt PNG.
  Image env(16, 8, 3, 0.5f);
  io::write_image(obj / "env.exr", env);
  std::vector<float> cells(16 * 8);
  for (int i = 0; i < 16 * 8; ++i) cells[static_cast<std::size_t>(i)] = (i % 16) < 8 ? 0.0f : 1.0f;
  io::ArrayHeader h;
  h.shape = {8, 16};
  io::write_array(obj / "cells.rla", h, cells.data());
  std::vector<float> w = {1, 1, 1, 2, 2, 2};
  io::ArrayHeader wh;
  wh.shape = {1, 2, 3};
  io::write_array(obj / "weights.rla", wh, w.data());
  write_file_atomic(obj / "dirs.json",
                    R"({"directions": [[0, 0, 1], [0, 1, 0]], "intensities": [[1,1,1],[1,1,1]]})");
  std::string bad = cli::png_bytes(pattern(8, 8));
  bad[bad.size() / 2] ^= 0x55;  // breaks the IDAT CRC
  write_file_atomic(obj / "cells.png", bad);
  write_file_atomic(obj / "framesobj" / "contact_sheet.png", cli::png_bytes(pattern(20, 10)));

  core::Graph g;
  auto mk = [](std::string id, std::string kind, std::vector<core::InputSlot> in,
               std::vector<std::string> outs) {
    core::Node n;
    n.id = std::move(id);
    n.kind = std::move(kind);
    n.version = 1;
    n.inputs = std::move(in);
    n.outputs = std::move(outs);
    return n;
  };
  g.add(mk("directions", "light_directions", {}, {"directions.json"}));
  g.add(mk("stack", "stack", {}, {"stack.rla"}));
  g.add(mk("cells/e", "voronoi", {{"lights", {core::output_of("directions", "directions.json")}}},
           {"cells.rla", "envmap.exr", "cells.png"}));
  g.add(mk("weights/e", "integrate", {{"cells", {core::output_of("cells/e", "cells.rla")}}},
           {"weights.rla", "weights.json"}));
  g.add(mk("relight/e", "relight",
           {{"stack", {core::output_of("stack", "stack.rla")}},
            {"weights", {core::output_of("weights/e", "weights.rla")}}},
           {"relit/"}));
  g.add(mk("frames/e", "frames", {{"frames", {core::output_of("relight/e", "relit/")}}},
           {"frames/"}));
  g.publish("cells/e", "cells.png", "cells/e.png");
  g.publish("frames/e", "frames/", "frames/e");

  auto node = [](std::string id, std::string kind, std::string state, json outputs) {
    return json{{"id", id},        {"kind", kind},   {"state", state},
                {"reason", "new"}, {"seconds", 0.5}, {"outputs", outputs}};
  };
  json nodes = json::array(
      {node("directions", "light_directions", "ran", {{"directions.json", "dirs.json"}}),
       node("stack", "stack", "failed", json::object()),
       node("cells/e", "voronoi", "ran",
            {{"cells.rla", "cells.rla"}, {"envmap.exr", "env.exr"}, {"cells.png", "cells.png"}}),
       node("weights/e", "integrate", "cached", {{"weights.rla", "weights.rla"}}),
       node("relight/e", "relight", "skipped", json::object()),
       node("frames/e", "frames", "skipped", json::object())});
  nodes[1]["error"] = "images/light_3.png: corrupt PNG";
  json run = {{"total", 6},
              {"ran", 3},
              {"cached", 1},
              {"failed", 1},
              {"skipped", 2},
              {"seconds", 1.0},
              {"nodes", nodes},
              {"pipeline", "p.yaml"},
              {"capture", "c.yaml"},
              {"decisions", {{"background", {{"value", false}, {"reason", "no mask"}}}}}};
  write_file_atomic(out / "run.json", run.dump());

  const std::string html = cli::render_run_report({out, cache, &g});
  // Every image is a PNG data URI; the corrupt cells.png and the skipped frames are placeholders.
  int images = 0;
  for (auto at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1)) {
    ++images;
    const auto src = html.find(" src=\"", at);
    REQUIRE(src != std::string::npos);
    CHECK(html.compare(src + 6, 22, "data:image/png;base64,") == 0);
  }
  CHECK(images >= 2);  // env map with cells, weights map
  CHECK(html.find("data-missing=\"result-e cells.png\"") != std::string::npos);
  CHECK(html.find("CRC") != std::string::npos);
  CHECK(html.find("data-missing=\"frames\"") != std::string::npos);
  CHECK(html.find("node &#39;frames/e&#39; was skipped") != std::string::npos);
  CHECK(html.find("id=\"failed\"") != std::string::npos);
  CHECK(html.find("images/light_3.png: corrupt PNG") != std::string::npos);
  CHECK(html.find("data-status=\"failed\"") != std::string::npos);
  CHECK(html.find("no mask") != std::string::npos);
  CHECK(html.find("<circle class=\"light\"") != std::string::npos);
  CHECK(html.find("http:") == std::string::npos);
  CHECK(html.find("https:") == std::string::npos);
  CHECK(html.find("file://") == std::string::npos);
  // Nothing published exists, so nothing is linked.
  CHECK(html.find("href=") == std::string::npos);

  // No run.json: a page that says so, not an exception.
  fs::remove(out / "run.json");
  const std::string none = cli::render_run_report({out, cache, &g});
  CHECK(none.find("data-missing=\"run.json\"") != std::string::npos);
}
