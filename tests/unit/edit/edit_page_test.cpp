// The editor page writer (src/edit): the YAML tree and sections the page rewrites, the page's
// embedded data (grid, masks, lights), escaping, and the errors on bad input.
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "edit/edit_page.h"
#include "edit/yaml_tree.h"
#include "io/image_io.h"

namespace fs = std::filesystem;
using namespace relight;
using nlohmann::json;

namespace {

fs::path work_dir(const char* name) {
  const fs::path d =
      fs::temp_directory_path() / fs::path(temporary_path_beside(name).filename());
  fs::create_directories(d);
  return d;
}

void grey_png(const fs::path& p, int w, int h, float v) {
  fs::create_directories(p.parent_path());
  io::write_image(p, Image(w, h, 3, v));
}

// A two-condition capture: object 8x6, balls 8x8, a 16x8 mask with pixels (3, 2) and (15, 7)
// set for condition `a` (`b` has no mask), lights a point with a name and a rectangle.
fs::path small_capture(const fs::path& d, const std::string& description, bool probes = true) {
  grey_png(d / "a.png", 8, 6, 0.4f);
  grey_png(d / "b.png", 8, 6, 0.6f);
  grey_png(d / "ball.png", 8, 8, 0.5f);
  Image mask(16, 8, 1, 0.0f);
  mask.data[2 * 16 + 3] = 1.0f;
  mask.data[7 * 16 + 15] = 1.0f;
  fs::create_directories(d / "masks");
  io::write_image(d / "masks" / "a.png", mask);
  std::string y =
      "# a comment kept as it is\n"
      "capture: tiny\n"
      "description: " + json(description).dump() + "\n"
      "conditions:\n"
      "  - id: a\n"
      "    role: reference\n"
      "    brackets: [{image: a.png, shutter: 1/60}]\n";
  if (probes) y += "    probe: {image: ball.png, circle: [4, 4, 3.5]}\n";
  y += "    lights:\n"
       "      - {name: bulb, theta: 60, phi: -45}\n"
       "      - {rect: [1, 2, 3, 2]}\n"
       "  - id: b\n"
       "    brackets: [{image: b.png, shutter: '1/30'}]\n";
  if (probes) y += "    probe: {image: ball.png, circle: [4, 4, 3.5]}\n";
  y += "# between the sections\nmask_sets:\n  low_freq:\n    a: masks/a.png\n"
       "# the end\n";
  write_file_atomic(d / "capture.yaml", y);
  return d / "capture.yaml";
}

json page_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"edit-data\">";
  const std::size_t a = html.find(open);
  REQUIRE(a != std::string::npos);
  const std::size_t b = html.find("</script>", a);
  REQUIRE(b != std::string::npos);
  std::string text = html.substr(a + open.size(), b - a - open.size());
  return json::parse(text);  // "<\/" is a JSON escape of "</"
}

std::string error_of(const fs::path& capture) {
  try {
    (void)edit::make_edit_page(capture, {});
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("yaml_tree keeps each scalar's text, plain or quoted, and the key order") {
  const json t = edit::yaml_tree("b: 1/60\na: '60'\nc: [x, \"y z\"]\nd:\ne: 0x1F\n", "t.yaml");
  REQUIRE(t.contains("m"));
  const json& m = t["m"];
  REQUIRE(m.size() == 5);
  CHECK(m[0][0] == json{{"p", "b"}});
  CHECK(m[0][1] == json{{"p", "1/60"}});
  CHECK(m[1][1] == json{{"q", "60"}});  // quoted: stays a string
  CHECK(m[2][1] == json::array({json{{"p", "x"}}, json{{"q", "y z"}}}));
  CHECK(m[3][1] == json{{"n", true}});
  CHECK(m[4][1] == json{{"p", "0x1F"}});  // as written, not as a number
  CHECK_THROWS_AS(edit::yaml_tree("a: [1, 2\n", "bad.yaml"), UserError);
}

TEST_CASE("yaml_sections cuts the file around conditions and mask_sets, keeping every other line") {
  const std::string text =
      "# head\ncapture: x\nconditions:\n  - id: a\n# before masks\n\nmask_sets:\n  s: {a: m.png}\n"
      "# tail\nground_truth: {scene: s.yaml}\n";
  const json s = edit::yaml_sections(text, "x.yaml");
  REQUIRE(s.size() == 5);
  CHECK(s[0]["text"] == "# head\ncapture: x\n");
  CHECK(s[1]["section"] == "conditions");
  CHECK(s[2]["text"] == "# before masks\n\n");  // comments before the next key stay
  CHECK(s[3]["section"] == "mask_sets");
  CHECK(s[4]["text"] == "# tail\nground_truth: {scene: s.yaml}\n");
  // No mask_sets: a section at the end, after a newline.
  const json t = edit::yaml_sections("conditions:\n  - id: a\ncapture: x", "y.yaml");
  REQUIRE(t.size() == 3);
  CHECK(t[0]["section"] == "conditions");
  CHECK(t[1]["text"] == "capture: x\n");
  CHECK(t[2]["section"] == "mask_sets");
  // A flow-style document is written whole.
  const json f = edit::yaml_sections("{capture: x, conditions: []}\n", "z.yaml");
  REQUIRE(f.size() == 1);
  CHECK(f[0]["section"] == "*");
}

TEST_CASE("the page embeds the grid of the masks, their pixels, the lights and the probes") {
  const fs::path d = work_dir("relight_edit_page");
  const edit::EditPage page = edit::make_edit_page(small_capture(d, "plain"), {});
  CHECK(page.width == 16);
  CHECK(page.height == 8);
  CHECK(page.conditions == 2);
  CHECK(page.probes == 2);
  CHECK(page.masks == 1);
  const json data = page_data(page.html);
  CHECK(data["width"] == 16);
  CHECK(data["height"] == 8);
  REQUIRE(data["conditions"].size() == 2);
  CHECK(data["conditions"][0]["role"] == "reference");
  CHECK(data["conditions"][1]["role"] == "normal");
  for (const auto& c : data["conditions"])
    CHECK(c["probe"].get<std::string>().rfind("data:image/png;base64,", 0) == 0);
  const json& lights = data["conditions"][0]["lights"];
  REQUIRE(lights.size() == 2);
  CHECK(lights[0]["kind"] == "direction");
  CHECK(lights[0]["theta"].get<double>() == doctest::Approx(60));
  CHECK(lights[0]["phi"].get<double>() == doctest::Approx(-45));
  CHECK(lights[0]["name"] == "bulb");
  CHECK(lights[1]["kind"] == "rect");
  CHECK(lights[1]["w"] == 3);
  // The mask's bits: exactly pixels (3, 2) and (15, 7), MSB first.
  REQUIRE(data["mask_sets"].size() == 1);
  const json& mask = data["mask_sets"][0]["masks"][0];
  CHECK(mask["condition"] == "a");
  CHECK(mask["path"] == "masks/a.png");
  CHECK(data["mask_sets"][0]["dir"] == "masks");
  const std::string b64 = mask["bits"];
  CHECK(b64 == "AAAAABAAAAAAAAAAAAAAAQ==");  // byte 4 = 0x10 (pixel 35), byte 15 = 0x01 (127)
  // Sections: the comments outside conditions and mask_sets are in the page's text parts.
  const json& s = data["sections"];
  REQUIRE(s.size() == 5);
  CHECK(s[0]["text"] == "# a comment kept as it is\ncapture: tiny\ndescription: \"plain\"\n");
  CHECK(s[2]["text"] == "# between the sections\n");
  CHECK(s[4]["text"] == "# the end\n");
  // --width other than the masks' is refused.
  edit::EditPageOptions o;
  o.width = 32;
  CHECK_THROWS_WITH_AS(edit::make_edit_page(d / "capture.yaml", o),
                       doctest::Contains("the masks are 16x8"), UserError);
}

TEST_CASE("names and descriptions are escaped in the HTML and cannot close the data script") {
  const fs::path d = work_dir("relight_edit_escape");
  const std::string nasty = "<b>bold</b> & \"quoted\" </script><script>alert(1)</script>";
  const edit::EditPage page = edit::make_edit_page(small_capture(d, nasty), {});
  CHECK(page.html.find("<b>bold</b>") == std::string::npos);
  CHECK(page.html.find("&lt;b&gt;bold&lt;/b&gt; &amp; &quot;quoted&quot;") != std::string::npos);
  CHECK(page.html.find("alert(1)</script>") == std::string::npos);
  // Exactly the page's two scripts close.
  std::size_t closes = 0;
  for (std::size_t at = page.html.find("</script>"); at != std::string::npos;
       at = page.html.find("</script>", at + 1))
    ++closes;
  CHECK(closes == 2);
  CHECK(page_data(page.html)["conditions"][0]["description"].is_string());
}

TEST_CASE("bad input: a missing capture and a capture without probes name the file") {
  const fs::path d = work_dir("relight_edit_bad");
  const std::string missing = error_of(d / "nope.yaml");
  CHECK(missing.find((d / "nope.yaml").string()) != std::string::npos);
  CHECK(missing.find("no such capture manifest") != std::string::npos);
  const fs::path capture = small_capture(d, "no probes", false);
  const std::string none = error_of(capture);
  CHECK(none.find(capture.string()) != std::string::npos);
  CHECK(none.find("no condition has a probe image") != std::string::npos);
  // An invalid manifest: validate's problems, with the file and line.
  write_file_atomic(d / "broken.yaml", "capture: x\nconditions:\n  - id: a\n    brakets: []\n");
  const std::string broken = error_of(d / "broken.yaml");
  CHECK(broken.find((d / "broken.yaml").string() + ":4:") != std::string::npos);
}
