// --set key.path=value on the YAML tree.
#include "manifest/overrides.h"

#include <doctest/doctest.h>

#include <string>

#include "base/error.h"

using relight::UserError;
using relight::manifest::apply_override;
using relight::manifest::split_override;

namespace {
std::string override_error(YAML::Node root, const std::string& key, const std::string& value) {
  try {
    apply_override(root, key, value);
  } catch (const UserError& e) {
    return e.what();
  }
  return "(no error)";
}
const char* kPipeline =
    "pipeline: office_room\n"
    "stages:\n  integrate: {kind: point}\n  hdr_merge:\n"
    "render:\n  envmaps: [a.hdr, b.hdr]\n  rotations: 8\n";
}  // namespace

TEST_CASE("apply_override replaces a value, parsed as YAML") {
  YAML::Node root = YAML::Load(kPipeline);
  apply_override(root, "render.rotations", "360");
  CHECK(root["render"]["rotations"].as<int>() == 360);
  apply_override(root, "stages.integrate.kind", "gaussian");
  CHECK(root["stages"]["integrate"]["kind"].as<std::string>() == "gaussian");
  apply_override(root, "render.rotations", "[0, 90]");
  REQUIRE(root["render"]["rotations"].IsSequence());
  CHECK(root["render"]["rotations"][1].as<int>() == 90);
  apply_override(root, "render.envmaps.1", "c.hdr");
  CHECK(root["render"]["envmaps"][1].as<std::string>() == "c.hdr");
  CHECK(root["render"]["envmaps"][0].as<std::string>() == "a.hdr");
}

TEST_CASE("apply_override may add a last key, also under an empty mapping") {
  YAML::Node root = YAML::Load(kPipeline);
  apply_override(root, "render.exposure_stops", "-1");
  CHECK(root["render"]["exposure_stops"].as<double>() == -1.0);
  apply_override(root, "stages.hdr_merge.weighting", "uniform");
  CHECK(root["stages"]["hdr_merge"]["weighting"].as<std::string>() == "uniform");
}

TEST_CASE("apply_override names a path that does not exist") {
  YAML::Node root = YAML::Load(kPipeline);
  CHECK(override_error(root, "rendr.rotations", "3") ==
        "--set rendr.rotations=3: no key 'rendr' under the top level, did you mean 'render'?");
  CHECK(override_error(root, "stages.integrat.kind", "point") ==
        "--set stages.integrat.kind=point: no key 'integrat' under 'stages', did you mean "
        "'integrate'?");
  CHECK(override_error(root, "render.rotations.x", "1") ==
        "--set render.rotations.x=1: 'render.rotations' is not a mapping or list, so it has no "
        "key 'x'");
  CHECK(override_error(root, "render.envmaps.5", "x") ==
        "--set render.envmaps.5=x: 'render.envmaps' is a list of 2 entries, found index '5'");
  CHECK(override_error(root, "render..x", "1") ==
        "--set render..x=1: expected key.path with no empty part");
  CHECK(override_error(root, "render.rotations", "[1, 2") ==
        "--set render.rotations=[1, 2: the value is not valid YAML: end of sequence flow not "
        "found");
}

TEST_CASE("split_override") {
  auto [k, v] = split_override("render.rotations=360");
  CHECK(k == "render.rotations");
  CHECK(v == "360");
  auto [k2, v2] = split_override("a.b=x=y");
  CHECK(k2 == "a.b");
  CHECK(v2 == "x=y");
  CHECK_THROWS_WITH_AS(split_override("render.rotations"),
                       "--set render.rotations: expected key.path=value, found no '='", UserError);
  CHECK_THROWS_WITH_AS(split_override("=3"),
                       "--set =3: expected key.path=value, found an empty key", UserError);
}
