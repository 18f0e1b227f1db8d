// How the report finds artifacts: by the outputs stage kinds declare (stages::StageKind), not
// by file name. A node whose kind does not declare an output is passed over even when it
// lists a file of that name, the file of an output is the one its kind declares, and a
// node's "weights" slot wins over the nearest weights-writing ancestor.
#include "report/run_results.h"

#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "core/graph.h"
#include "report_test_util.h"
#include "stages/stage.h"

using namespace relight;
using report::test::make_node;
using report::test::TempDir;

namespace {

std::string declared(std::string_view kind, std::string_view output) {
  const stages::StageKind* k = stages::find_stage_kind(kind);
  REQUIRE(k != nullptr);
  const stages::OutputDecl* o = k->output(output);
  REQUIRE(o != nullptr);
  return std::string(o->file);
}

}  // namespace

TEST_CASE("report: artifacts are found by the declared output, not by the file name") {
  const std::string env_file = declared("voronoi", "envmap");
  const std::string cells_file = declared("voronoi", "cells");
  const std::string weights_file = declared("integrate", "weights");
  core::Graph g;
  g.add(
      make_node("cells/e", "voronoi", {}, {cells_file, env_file, declared("voronoi", "preview")}));
  // Nearer to relight, and listing a file called like the env map, but its kind (stack)
  // declares no env map: the report must not take it.
  g.add(make_node("stack", "stack", {}, {declared("stack", "stack"), env_file}));
  g.add(make_node("weights/e", "integrate", {{"cells", {core::output_of("cells/e", cells_file)}}},
                  {weights_file, declared("integrate", "angles")}));
  g.add(make_node("other_weights", "integrate", {}, {weights_file}));
  g.add(make_node("relight/e", "relight",
                  {{"stack", {core::output_of("stack", declared("stack", "stack"))}},
                   {"weights", {core::output_of("other_weights", weights_file)}},
                   {"extra", {core::output_of("weights/e", weights_file)}}},
                  {declared("relight", "relit")}));
  TempDir t;
  const report::RunResults run(g, t.path, t.path / "cache");
  CHECK_FALSE(run.loaded());  // no run.json: the graph is still searched
  const auto anc = run.ancestors(g.index_of("relight/e"));
  REQUIRE(anc.size() == 4);
  CHECK(g.nodes()[anc[0]].id == "stack");  // BFS: the stack is nearer than cells/e

  const auto env = run.nearest_with(anc, "envmap");
  REQUIRE(env.has_value());
  CHECK(env->node == "cells/e");
  CHECK(env->file == env_file);
  CHECK_FALSE(run.writes(*g.find("stack"), "envmap"));
  CHECK(run.writes(*g.find("cells/e"), "envmap"));

  // The relight node's own weights slot, not the nearest weights writer.
  const auto w = run.weights_of(anc, "relight/e");
  REQUIRE(w.has_value());
  CHECK(w->node == "other_weights");
  CHECK(w->file == weights_file);

  // An output the kind does not declare, an unknown node.
  CHECK_FALSE(run.artifact("stack", "masks").has_value());
  CHECK_FALSE(run.artifact("no/such/node", "envmap").has_value());
  CHECK_FALSE(run.nearest_with(anc, "masks").has_value());
  // Declared but not produced (no run.json): the reason names the node.
  const auto preview = run.artifact("cells/e", "preview");
  REQUIRE(preview.has_value());
  CHECK_FALSE(run.path(*preview).has_value());
  CHECK(run.why_missing(*preview).find("cells/e") != std::string::npos);
}
