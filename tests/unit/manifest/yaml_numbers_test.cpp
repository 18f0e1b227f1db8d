// Numbers as YAML 1.2's core schema reads them (the editors' YAML language server does), the
// same in a manifest file and in `--set`: 1e-3 and 1e1 used to be refused as "expected a
// number"; 0x1F and 0o17 are integers; .inf/.nan are numbers that no field allows, and the
// message says so.
#include <doctest/doctest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "manifest/decode.h"
#include "manifest/pipeline.h"

namespace fs = std::filesystem;
using namespace relight::manifest;
using relight::manifest::detail::YType;

namespace {

fs::path repo() { return fs::path(RELIGHT_TEST_DATA).parent_path().parent_path(); }

YType type_of(const std::string& text) { return detail::ytype(YAML::Load("v: " + text)["v"]); }
double value_of(const std::string& text) {
  return detail::scalar_number(YAML::Load("v: " + text)["v"]);
}

// The problems of tests/manifests/valid/pipeline_office.yaml with `exposure_stops: TEXT` written
// in the file itself (a scratch copy whose relative paths are made absolute).
std::string exposure_problems_in_file(const std::string& text) {
  const fs::path src = repo() / "tests/manifests/valid/pipeline_office.yaml";
  std::ifstream in(src);
  std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string up = "../../../", abs = repo().string() + "/";
  for (auto at = body.find(up); at != std::string::npos; at = body.find(up, at + abs.size()))
    body.replace(at, up.size(), abs);
  auto at = body.find("exposure_stops: -1.5");
  REQUIRE(at != std::string::npos);
  body.replace(at, 20, "exposure_stops: " + text);
  std::random_device rd;
  fs::path file = fs::temp_directory_path() / ("relight_numbers_" + std::to_string(rd()) + ".yaml");
  std::ofstream(file) << body;
  Problems q;
  check_pipeline(file, q, {});
  fs::remove(file);
  return q.str();
}

}  // namespace

TEST_CASE("plain scalars resolve as YAML 1.2's core schema says") {
  for (const char* t : {"0", "-3", "+12", "0x1F", "0o17", "017"})
    CHECK_MESSAGE(type_of(t) == YType::integer, t);
  for (const char* t : {"1e-3", "1e1", "1E+2", ".5", "-.5e2", "3.", "1.5", ".inf", "-.inf", ".NaN"})
    CHECK_MESSAGE(type_of(t) == YType::number, t);
  for (const char* t : {"1_000", "0b101", "1e", "e3", ".", "1.2.3", "0x", "0o8", "-0x1F", "1/60",
                        "12abc", "inf", "nan", "'1'"})
    CHECK_MESSAGE(type_of(t) == YType::string, t);
  CHECK(value_of("1e-3") == 0.001);
  CHECK(value_of("1e1") == 10.0);
  CHECK(value_of("0x1F") == 31.0);
  CHECK(value_of("0o17") == 15.0);
  CHECK(value_of("017") == 17.0);  // 1.2: decimal (1.1 read it as octal 15)
  CHECK(value_of("-.5e2") == -50.0);
}

TEST_CASE("1e-1 and 0x2 are numbers in a manifest file and in --set alike") {
  const fs::path file = repo() / "tests/manifests/valid/pipeline_office.yaml";
  PipelineManifest p = load_pipeline(file, {"render.exposure_stops=1e-1", "render.rotations=0x2"});
  CHECK(p.render.exposure_stops.value == doctest::Approx(0.1));
  CHECK(p.render.rotations.value.size() == 2);
  CHECK(exposure_problems_in_file("1e-1").empty());
  CHECK(exposure_problems_in_file("5e-1").empty());
  CHECK(exposure_problems_in_file("1_0") != "");
}

TEST_CASE(".inf is a number that no field allows, and the message says so") {
  const fs::path file = repo() / "tests/manifests/valid/pipeline_office.yaml";
  Problems p;
  CHECK_FALSE(check_pipeline(file, p, {"render.exposure_stops=.inf"}).has_value());
  CHECK(p.str().find(".inf and .nan are not allowed here") != std::string::npos);
  std::string in_file = exposure_problems_in_file("-.inf");
  CHECK(in_file.find(".inf and .nan are not allowed here") != std::string::npos);
}
