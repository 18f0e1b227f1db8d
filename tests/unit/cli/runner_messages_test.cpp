// The one error boundary (cli::StageRunner, src/cli/runner.cpp) rewrites cache paths in a
// stage's message to what the user knows: the node, its output and its manifest location.
// Before, messages read ".../cache/objects/....json: directions[2] must be a unit vector" and
// ".../cache/tmp/.../frames/0000.exr: refusing to write Inf".
#include <doctest/doctest.h>

#include <string>

#include "cli/runner.h"
#include "core/graph.h"

using namespace relight;

TEST_CASE("a stage's message names the node and its output, never the cache") {
  core::Node node;
  node.id = "relight/sky";
  node.kind = "relight";
  node.location = "pipelines/light_stage.yaml:14:3";
  node.inputs.push_back({"lights", {core::output_of("light_directions", "directions.json")}});
  node.inputs.push_back({"envmap", {core::source("/home/u/sky.exr")}});
  core::NodeJob job;
  job.inputs["lights"] = {"/home/u/.relight-cache/objects/ab/abcdef0123.json"};
  job.inputs["envmap"] = {"/home/u/sky.exr"};
  job.output_dir = "/home/u/.relight-cache/tmp/relight-sky.1234/";

  std::string a = cli::without_cache_paths(
      node, job,
      "/home/u/.relight-cache/objects/ab/abcdef0123.json: directions[2] must be a unit vector");
  CHECK(a ==
        "'directions.json' (output of node 'light_directions'): directions[2] must be a unit "
        "vector (node 'relight/sky', from pipelines/light_stage.yaml:14:3)");
  std::string b = cli::without_cache_paths(
      node, job,
      "/home/u/.relight-cache/tmp/relight-sky.1234/frames/0000.exr: refusing to write Inf");
  CHECK(b.find(".relight-cache") == std::string::npos);
  CHECK(b.find("node 'relight/sky' output frames/0000.exr: refusing to write Inf") == 0);
  // A source file is the user's own path: kept as it is, nothing appended.
  std::string c = cli::without_cache_paths(node, job, "/home/u/sky.exr: not an EXR file");
  CHECK(c == "/home/u/sky.exr: not an EXR file");
}
