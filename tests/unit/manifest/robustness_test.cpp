// Messy but valid input that real captures bring, and the problems validate must report once:
// light tables with comments/CRLF/commas/no count line (the light_directions stage reads them,
// so validate must too), CRLF manifests, a missing object mask (one problem, not two), LDR env
// maps (a warning, not an error) and square light probes given as env maps (an error naming
// the command that unwraps them).
#include <doctest/doctest.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "io/image_io.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"

namespace fs = std::filesystem;
using namespace relight;
using namespace relight::manifest;

namespace {

struct Scratch {
  fs::path dir;
  Scratch() {
    std::random_device rd;
    dir = fs::temp_directory_path() / ("relight_manifest_robust_" + std::to_string(rd()));
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  void text(const std::string& name, const std::string& body) const {
    std::ofstream(dir / name, std::ios::binary) << body;
  }
};

// Three 4x3 light images and a mask, and a capture naming `directions`.
void light_stage_capture(const Scratch& s, const std::string& directions, bool mask = true,
                         const std::string& eol = "\n") {
  io::WriteOptions o;
  o.png_bit_depth = 8;
  for (int i = 0; i < 3; ++i)
    io::write_image(s.dir / fmt::format("l{}.png", i), Image(4, 3, 3, 0.5f), o);
  if (mask) io::write_image(s.dir / "mask.png", Image(4, 3, 1, 1.0f), o);
  s.text("lights.txt", directions);
  std::string c =
      "capture: messy\nobject_mask: mask.png\nlight_stage:\n  directions: lights.txt\n"
      "  convention: from_object\n  pattern: l{i}.png\n  count: 3\n";
  std::string out;
  for (char ch : c) out += ch == '\n' ? eol : std::string(1, ch);
  s.text("capture.yaml", out);
}

}  // namespace

TEST_CASE("validate reads light directions with the stage's grammar: comments, CRLF, commas") {
  for (const std::string dirs :
       {"3\n0 0 1\n0 1 0\n1 0 0\n",                                  // the public form
        "# x y z\r\n\r\n3\r\n0 0 1\r\n0 1 0\r\n1 0 0\r\n# end\r\n",  // comments, CRLF
        "0, 0, 1\n0,1,0\n1\t0\t0\n",                                 // commas, tabs, no count
        "\xEF\xBB\xBF"
        "3\n0 0 1\n0 1 0\n1 0 0\n"}) {  // a byte order mark
    Scratch s;
    light_stage_capture(s, dirs);
    Problems p;
    auto m = check_capture(s.dir / "capture.yaml", p);
    CHECK_MESSAGE(p.empty(), p.str());
    CHECK(m.has_value());
  }
  // And it still refuses what the stage refuses, naming the file and line.
  Scratch s;
  light_stage_capture(s, "3\n0 0 1\n0 1\n1 0 0\n");
  Problems p;
  CHECK_FALSE(check_capture(s.dir / "capture.yaml", p).has_value());
  REQUIRE(p.items.size() == 1);
  CHECK(p.items[0].message.find("lights.txt:3: expected three numbers 'x y z'") !=
        std::string::npos);
  Scratch t;
  light_stage_capture(t, "4\n0 0 1\n0 1 0\n1 0 0\n");
  Problems q;
  CHECK_FALSE(check_capture(t.dir / "capture.yaml", q).has_value());
  REQUIRE(q.items.size() == 1);
  CHECK(q.items[0].message.find("the count line says 4 lights, but 3 follow") != std::string::npos);
}

TEST_CASE("a capture manifest with CRLF line ends decodes like one with LF") {
  Scratch s;
  light_stage_capture(s, "3\n0 0 1\n0 1 0\n1 0 0\n", true, "\r\n");
  Problems p;
  auto m = check_capture(s.dir / "capture.yaml", p);
  CHECK_MESSAGE(p.empty(), p.str());
  REQUIRE(m.has_value());
  REQUIRE(m->light_stage.has_value());
  CHECK(m->light_stage->images.size() == 3);
  CHECK(m->name.value == "messy");
}

TEST_CASE("a missing object mask of a light-stage capture is one problem, not two") {
  Scratch s;
  light_stage_capture(s, "3\n0 0 1\n0 1 0\n1 0 0\n", false);
  Problems p;
  CHECK_FALSE(check_capture(s.dir / "capture.yaml", p).has_value());
  REQUIRE(p.items.size() == 1);
  CHECK(p.items[0].message.find("object_mask: file not found") != std::string::npos);
}

TEST_CASE("env maps: an LDR picture is a warning, a square light probe an error with the fix") {
  Scratch s;
  io::WriteOptions o;
  o.png_bit_depth = 8;
  io::write_image(s.dir / "ldr.png", Image(8, 4, 3, 0.5f), o);
  io::write_image(s.dir / "probe.exr", Image(8, 8, 3, 0.5f));
  io::write_image(s.dir / "hdr.exr", Image(8, 4, 3, 0.5f));
  s.text("p.yaml",
         "pipeline: light_stage\nstages: {integrate: {kind: point}}\nrender:\n  envmaps: [ldr.png, "
         "hdr.exr]\n");
  Problems p;
  auto m = check_pipeline(s.dir / "p.yaml", p);
  CHECK_MESSAGE(p.empty(), p.str());
  REQUIRE(m.has_value());
  REQUIRE(m->warnings.size() == 1);
  CHECK(m->warnings[0].loc.line == 4);
  CHECK(m->warnings[0].message.find("render.envmaps[0]: ") == 0);
  CHECK(m->warnings[0].message.find("ldr.png is an 8/16-bit PNG picture") != std::string::npos);
  s.text("q.yaml",
         "pipeline: light_stage\nstages: {integrate: {kind: point}}\nrender:\n  envmaps: "
         "[probe.exr]\n");
  Problems q;
  CHECK_FALSE(check_pipeline(s.dir / "q.yaml", q).has_value());
  REQUIRE(q.items.size() == 1);
  CHECK(q.items[0].message.find("found 8x8 (a square image is a light probe") != std::string::npos);
  CHECK(q.items[0].message.find("--from angular") != std::string::npos);
}
