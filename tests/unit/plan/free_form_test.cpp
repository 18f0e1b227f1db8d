// The free-form planner (src/plan/free_form.cpp): exposures read as the office planner reads
// them (plan/exposure.h: aperture and ISO from EXIF when the manifest leaves them out, shutters
// checked against EXIF), stages.hdr_merge reaching its merges, the compacted stack when the
// capture has an object mask and the background is composited, and the graph's shape.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <exiv2/exiv2.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <variant>

#include "plan/plan.h"
#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"

namespace fs = std::filesystem;
using namespace relight;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("relight_ff_plan_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// An 8-bit JPEG with EXIF exposure time t_num/t_den s, f-number and ISO.
void write_jpeg(const fs::path& p, int t_num, int t_den, double f_number, int iso) {
  cv::Mat m(12, 16, CV_8UC3, cv::Scalar(90, 90, 90));
  REQUIRE(cv::imwrite(p.string(), m));
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  Exiv2::Image::AutoPtr im = Exiv2::ImageFactory::open(p.string());
  im->readMetadata();
  Exiv2::ExifData data;
  data["Exif.Photo.ExposureTime"] =
      Exiv2::URational(static_cast<std::uint32_t>(t_num), static_cast<std::uint32_t>(t_den));
  data["Exif.Photo.FNumber"] = Exiv2::URational(static_cast<std::uint32_t>(f_number * 10), 10);
  data["Exif.Photo.ISOSpeedRatings"] = static_cast<std::uint16_t>(iso);
  im->setExifData(data);
  im->writeMetadata();
#pragma GCC diagnostic pop
}

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

/// Two conditions lit by manual lights (no ball needed); `b_bracket` is condition b's bracket.
plan::Plan plan_of(const fs::path& d, const std::string& b_bracket, bool mask,
                   const std::string& stages = "{}") {
  write_text(d / "pipeline.yaml", "pipeline: free_form\nstages: " + stages +
                                      "\nrender:\n  envmaps: [env.hdr]\n  rotations: 1\n");
  std::string y = "capture: ff_exif\ncamera: {response: gamma, gamma: 2.2}\n" +
                  std::string(mask ? "object_mask: mask.png\n" : "") +
                  "conditions:\n"
                  "  - id: ref\n    role: reference\n    brackets: [{image: ref.jpg}]\n"
                  "    lights: [{theta: 30, phi: 10}]\n"
                  "  - id: b\n    brackets: [" +
                  b_bracket + "]\n    lights: [{theta: 60, phi: -40}]\n";
  write_text(d / "capture.yaml", y);
  const auto pipeline = manifest::load_pipeline(d / "pipeline.yaml");
  const auto capture = manifest::load_capture(d / "capture.yaml");
  return plan::plan_pipeline(pipeline, capture);
}

bool has_input(const core::Node& n, const std::string& slot) {
  for (const auto& s : n.inputs)
    if (s.name == slot) return true;
  return false;
}

}  // namespace

TEST_CASE("free-form planner: aperture and ISO from EXIF, like the office planner") {
  const fs::path d = fresh_dir("exif");
  // Same shutter and aperture, condition b at ISO 400: 2 stops more than the reference.
  write_jpeg(d / "ref.jpg", 1, 100, 8.0, 100);
  write_jpeg(d / "b.jpg", 1, 100, 8.0, 400);
  cv::imwrite((d / "env.hdr").string(), cv::Mat(8, 16, CV_32FC3, cv::Scalar(1, 1, 1)));
  const plan::Plan plan = plan_of(d, "{image: b.jpg}", false);
  // Exposures differ, so every condition is merged into the reference's units.
  const core::Node* h = plan.graph.find("hdr/b");
  REQUIRE(h != nullptr);
  REQUIRE(h->params["exposures"].size() == 1);
  CHECK(h->params["exposures"][0].get<double>() == doctest::Approx(4.0));
  CHECK(plan.graph.find("hdr/ref")->params["exposures"][0].get<double>() == doctest::Approx(1.0));
  CHECK(plan.decisions["exposure.b.iso"]["value"].get<double>() == doctest::Approx(400));
  CHECK(plan.decisions["exposure.b.iso"]["reason"] == "read from EXIF");
  CHECK(plan.decisions["stack.input"]["value"] == "hdr_merge");

  // A manifest shutter that disagrees with EXIF wins, with a warning in the decisions.
  const plan::Plan p2 = plan_of(d, "{image: b.jpg, shutter: '1/25'}", false);
  CHECK(p2.graph.find("hdr/b")->params["exposures"][0].get<double>() == doctest::Approx(16.0));
  REQUIRE(p2.decisions.contains("exposure.b.warnings"));
  CHECK(p2.decisions["exposure.b.warnings"][0].get<std::string>().find("EXIF exposure time") !=
        std::string::npos);

  // Same exposure everywhere (ISO 100 both): one picture per condition straight into the stack.
  write_jpeg(d / "b.jpg", 1, 100, 8.0, 100);
  const plan::Plan p3 = plan_of(d, "{image: b.jpg}", false);
  CHECK(p3.graph.find("hdr/b") == nullptr);
  CHECK(p3.decisions["stack.input"]["value"] == "pictures");
}

TEST_CASE("free-form planner: the stack holds only the object's pixels with a mask") {
  const fs::path d = fresh_dir("compact");
  write_jpeg(d / "ref.jpg", 1, 100, 8.0, 100);
  write_jpeg(d / "b.jpg", 1, 100, 8.0, 100);
  cv::imwrite((d / "env.hdr").string(), cv::Mat(8, 16, CV_32FC3, cv::Scalar(1, 1, 1)));
  cv::imwrite((d / "mask.png").string(), cv::Mat(12, 16, CV_8UC1, cv::Scalar(255)));
  const plan::Plan plan = plan_of(d, "{image: b.jpg}", true);
  const core::Node* stack = plan.graph.find("stack");
  REQUIRE(stack != nullptr);
  CHECK(has_input(*stack, "mask"));
  CHECK(std::find(stack->outputs.begin(), stack->outputs.end(), "pixels.rla") !=
        stack->outputs.end());
  // The frames node relights (fused with the encoding: no relight/<env> without ground truth).
  CHECK(plan.graph.find("relight/env") == nullptr);
  const core::Node* frames = plan.graph.find("frames/env");
  REQUIRE(frames != nullptr);
  CHECK(has_input(*frames, "pixels"));
  CHECK(plan.decisions["stack_object_pixels_only"]["value"] == true);
  // Without the mask: the full frames.
  const plan::Plan full = plan_of(d, "{image: b.jpg}", false);
  CHECK_FALSE(has_input(*full.graph.find("stack"), "mask"));
  CHECK_FALSE(has_input(*full.graph.find("frames/env"), "pixels"));
  CHECK(full.decisions["stack_object_pixels_only"]["value"] == false);
}

TEST_CASE("free-form planner: stages.hdr_merge reaches every merge") {
  const fs::path d = fresh_dir("hdr_params");
  write_jpeg(d / "ref.jpg", 1, 100, 8.0, 100);
  write_jpeg(d / "b.jpg", 1, 100, 8.0, 400);  // exposures differ: both conditions merged
  cv::imwrite((d / "env.hdr").string(), cv::Mat(8, 16, CV_32FC3, cv::Scalar(1, 1, 1)));
  const plan::Plan plain = plan_of(d, "{image: b.jpg}", false);
  CHECK_FALSE(plain.graph.find("hdr/b")->params.contains("domain"));
  const plan::Plan p = plan_of(d, "{image: b.jpg}", false, "{hdr_merge: {domain: linear}}");
  for (const char* id : {"hdr/ref", "hdr/b"}) CHECK(p.graph.find(id)->params["domain"] == "linear");
}

TEST_CASE("free-form planner: one light node per condition feeding the light set") {
  const fs::path d = fresh_dir("shape");
  write_jpeg(d / "ref.jpg", 1, 100, 8.0, 100);
  write_jpeg(d / "b.jpg", 1, 100, 8.0, 100);
  cv::imwrite((d / "env.hdr").string(), cv::Mat(8, 16, CV_32FC3, cv::Scalar(1, 1, 1)));
  const plan::Plan p = plan_of(d, "{image: b.jpg}", false);
  // light/ref, light/b, directions, stack; per env map cells, weights, frames (which relights;
  // no mask: no background; no ground truth: no relight/<env> and no truth).
  CHECK(p.graph.nodes().size() == 7);
  const core::Node* dirs = p.graph.find("directions");
  REQUIRE(dirs != nullptr);
  CHECK(dirs->kind == "collect_directions");
  REQUIRE(dirs->inputs.size() == 1);
  REQUIRE(dirs->inputs[0].refs.size() == 2);
  CHECK(std::get<core::NodeOutputRef>(dirs->inputs[0].refs[0]).node == "light/ref");
  CHECK(std::get<core::NodeOutputRef>(dirs->inputs[0].refs[1]).node == "light/b");
  const core::Node* frames = p.graph.find("frames/env");
  REQUIRE(frames != nullptr);
  const core::Node* stack = p.graph.find("stack");
  REQUIRE(stack != nullptr);
  CHECK(frames->inputs.at(0).name == "stack");
  CHECK(frames->inputs.at(0).refs.at(0) == core::output_of("stack", stack->outputs.at(0)));
}
