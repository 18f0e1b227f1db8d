// report.html: render_run_report on a hand-made run (run.json + cache objects): a corrupt or
// missing image becomes a placeholder, every <img> is a PNG data URI, nothing points outside
// the page, a failed node is named; the weights of every rotation (heat strip pixels, the
// viewer's 16-bit log codes against the array) and the early-failure rule (an existing page is
// kept byte for byte).
#include "report/page.h"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "base/files.h"
#include "core/graph.h"
#include "io/image_io.h"
#include "report/encode.h"
#include "report_test_util.h"

namespace fs = std::filesystem;
using namespace relight;
using nlohmann::json;
using report::test::make_node;
using report::test::pattern;
using report::test::TempDir;

TEST_CASE("report: corrupt and missing images become placeholders, a failed node is named") {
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
  std::string bad = report::png_bytes(pattern(8, 8));
  bad[bad.size() / 2] ^= 0x55;  // breaks the IDAT CRC
  write_file_atomic(obj / "cells.png", bad);
  write_file_atomic(obj / "framesobj" / "contact_sheet.png", report::png_bytes(pattern(20, 10)));

  core::Graph g;
  g.add(make_node("directions", "light_directions", {}, {"directions.json"}));
  g.add(make_node("stack", "stack", {}, {"stack.rla"}));
  g.add(make_node("cells/e", "voronoi",
                  {{"lights", {core::output_of("directions", "directions.json")}}},
                  {"cells.rla", "envmap.exr", "cells.png"}));
  g.add(make_node("weights/e", "integrate", {{"cells", {core::output_of("cells/e", "cells.rla")}}},
                  {"weights.rla", "weights.json"}));
  g.add(make_node("relight/e", "relight",
                  {{"stack", {core::output_of("stack", "stack.rla")}},
                   {"weights", {core::output_of("weights/e", "weights.rla")}}},
                  {"relit/"}));
  g.add(make_node("frames/e", "frames", {{"frames", {core::output_of("relight/e", "relit/")}}},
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

  const std::string html = report::render_run_report({out, cache, &g});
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
  const std::string none = report::render_run_report({out, cache, &g});
  CHECK(none.find("data-missing=\"run.json\"") != std::string::npos);
}

namespace {

std::string unbase64(std::string_view s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  int bits = 0, acc = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) break;
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

// The value of attribute `name` of the first element holding `marker` (after it).
std::string attr_after(const std::string& html, const std::string& marker,
                       const std::string& name) {
  const auto at = html.find(marker);
  if (at == std::string::npos) return {};
  const auto a = html.find(" " + name + "=\"", at);
  if (a == std::string::npos) return {};
  const auto b = a + name.size() + 3;
  return html.substr(b, html.find('"', b) - b);
}

}  // namespace

TEST_CASE("report: weights of every rotation: heat strip, rotation picker and the viewer's data") {
  TempDir t;
  const fs::path out = t.path / "out", cache = t.path / "cache", obj = cache / "objects";
  fs::create_directories(out);
  fs::create_directories(obj);
  Image env(16, 8, 3, 0.5f);
  io::write_image(obj / "env.exr", env);
  std::vector<float> cells(16 * 8);
  for (int i = 0; i < 16 * 8; ++i) cells[static_cast<std::size_t>(i)] = (i % 16) < 8 ? 0.0f : 1.0f;
  io::ArrayHeader h;
  h.shape = {8, 16};
  io::write_array(obj / "cells.rla", h, cells.data());
  // 3 rotations x 2 lights x RGB; light 1 is 1000x light 0 at rotation 2.
  const std::vector<float> w = {1,      1,      1,      2, 2, 2,  //
                                3,      3,      3,      0, 0, 0,  //
                                0.004f, 0.004f, 0.004f, 4, 4, 4};
  io::ArrayHeader wh;
  wh.shape = {3, 2, 3};
  io::write_array(obj / "weights.rla", wh, w.data());
  write_file_atomic(obj / "weights.json", R"({"angles_deg": [0, 120, 240]})");
  core::Graph g;
  core::Node c;
  c.id = "cells/e";
  c.kind = "voronoi";
  c.version = 1;
  c.outputs = {"cells.rla", "envmap.exr"};
  g.add(c);
  core::Node wn;
  wn.id = "weights/e";
  wn.kind = "integrate";
  wn.version = 1;
  wn.params = {{"kind", "point"}};
  wn.inputs = {{"cells", {core::output_of("cells/e", "cells.rla")}}};
  wn.outputs = {"weights.rla", "weights.json"};
  g.add(wn);
  core::Node r;
  r.id = "relight/e";
  r.kind = "relight";
  r.version = 1;
  r.params = {{"normalise", "none"}, {"exposure_stops", 1.5}};
  r.inputs = {{"weights", {core::output_of("weights/e", "weights.rla")}}};
  r.outputs = {"relit/"};
  g.add(r);
  core::Node f;
  f.id = "frames/e";
  f.kind = "frames";
  f.version = 1;
  f.inputs = {{"frames", {core::output_of("relight/e", "relit/")}}};
  f.outputs = {"frames/"};
  g.add(f);
  json nodes = json::array(
      {{{"id", "cells/e"},
        {"kind", "voronoi"},
        {"state", "ran"},
        {"outputs", {{"cells.rla", "cells.rla"}, {"envmap.exr", "env.exr"}}}},
       {{"id", "weights/e"},
        {"kind", "integrate"},
        {"state", "ran"},
        {"outputs", {{"weights.rla", "weights.rla"}, {"weights.json", "weights.json"}}}},
       {{"id", "relight/e"}, {"kind", "relight"}, {"state", "failed"}},
       {{"id", "frames/e"}, {"kind", "frames"}, {"state", "skipped"}}});
  write_file_atomic(
      out / "run.json",
      json{{"nodes", nodes}, {"total", 4}, {"ran", 2}, {"failed", 1}, {"skipped", 1}}.dump());
  const std::string html = report::render_run_report({out, cache, &g});

  // Heat strip: one PNG pixel per (rotation, light), brightest where the weight is largest.
  const std::string heat_src =
      attr_after(html, "data-name=\"result-e weights by rotation\"", "src");
  REQUIRE(heat_src.rfind("data:image/png;base64,", 0) == 0);
  write_file_atomic(t.path / "heat.png", unbase64(heat_src.substr(22)));
  const Image heat = io::read_image(t.path / "heat.png");
  REQUIRE(heat.width == 3);
  REQUIRE(heat.height == 2);
  CHECK(heat.at(2, 1, 1) > heat.at(0, 1, 1));  // 4 (largest) brighter than 2
  CHECK(heat.at(0, 1, 1) > heat.at(0, 0, 1));  // 2 brighter than 1
  CHECK(heat.at(1, 1, 0) == 0.0f);             // a zero weight is black
  CHECK(heat.at(1, 1, 2) == 0.0f);
  // 0.004 is three decades below 4: the bottom of the colour scale, viridis(0).
  CHECK(static_cast<int>(std::lround(heat.at(2, 0, 0) * 255)) == 68);

  // Rotation picker over the 3 rotations, angles from weights.json.
  CHECK(html.find("id=\"result-e-rotation\"") != std::string::npos);
  CHECK(attr_after(html, "id=\"result-e-rotation\"", "max") == "2");
  CHECK(html.find("rotation 1 of 3 (0°)") != std::string::npos);
  CHECK(attr_after(html, "class=\"wviewer\"", "data-angles") == "0,120,240");
  // The viewer's weights decode to the array, every rotation.
  const double scale = std::stod(attr_after(html, "class=\"wviewer\"", "data-scale"));
  CHECK(scale == doctest::Approx(4.0));
  const std::string codes = unbase64(attr_after(html, "class=\"wviewer\"", "data-weights"));
  REQUIRE(codes.size() == w.size() * 2);
  for (std::size_t q = 0; q < w.size(); ++q) {
    const auto code =
        static_cast<std::uint16_t>(static_cast<unsigned char>(codes[2 * q]) |
                                   (static_cast<unsigned char>(codes[2 * q + 1]) << 8));
    CHECK(report::weight_from_code(code, scale) == doctest::Approx(w[q]).epsilon(3e-4));
  }
  // The cell of every pixel, for the weight map of any rotation: left half 0, right half 1.
  CHECK(attr_after(html, "class=\"wviewer\"", "data-lw") == "16");
  const std::string lab = unbase64(attr_after(html, "class=\"wviewer\"", "data-labels"));
  REQUIRE(lab.size() == 16 * 8 * 2);
  CHECK(lab[2 * 3] == 0);
  CHECK(lab[2 * 12] == 1);
  // The static bar chart is rotation 0 (luminance 1 and 2) on the axis of all rotations (4).
  CHECK(attr_after(html, "id=\"result-e-weights\"", "data-vmax") == "4");
  const auto bars = html.find("id=\"result-e-weights\"");
  CHECK(std::stod(attr_after(html.substr(bars), "<rect class=\"bar\"", "data-value")) ==
        doctest::Approx(1.0));
  // How the frames are made: normalisation and exposure from the relight node's params.
  CHECK(html.find("none: frames in the env map&#39;s radiance units") != std::string::npos);
  CHECK(html.find("+1.5 f-stops") != std::string::npos);
  CHECK(html.find("kind: point") != std::string::npos);
}

TEST_CASE("report: a run that stops before any node keeps an existing page, else writes one") {
  TempDir t;
  const fs::path out = t.path / "out";
  const std::string error = "p.yaml:3:1: stages: expected a mapping <found> a list";
  // No page yet: a failure page naming the error (escaped) is written, and nothing is printed.
  CHECK(report::report_early_failure(out, "p.yaml", "c.yaml", error).empty());
  const std::string page = read_file_text(out / "report.html");
  CHECK(page.find("data-status=\"failed\"") != std::string::npos);
  CHECK(page.find("stages: expected a mapping &lt;found&gt; a list") != std::string::npos);
  CHECK(page.find("<img") == std::string::npos);
  // A page exists (a previous run's): byte for byte untouched, and a note says so.
  write_file_atomic(out / "report.html", "<html>previous run</html>");
  const std::string note = report::report_early_failure(out, "p.yaml", "c.yaml", error);
  CHECK(note.find("was not updated") != std::string::npos);
  CHECK(read_file_text(out / "report.html") == "<html>previous run</html>");
  // No output folder known: nothing written anywhere.
  CHECK(report::report_early_failure({}, "p.yaml", "c.yaml", error).empty());
}
