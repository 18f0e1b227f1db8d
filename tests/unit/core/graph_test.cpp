#include "core/graph.h"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "base/error.h"
#include "core/hash.h"

using namespace relight;
using namespace relight::core;

namespace {

Node node(std::string id, std::vector<InputSlot> inputs = {},
          std::vector<std::string> outputs = {"out.txt"}) {
  Node n;
  n.id = std::move(id);
  n.kind = "toy";
  n.version = 1;
  n.inputs = std::move(inputs);
  n.outputs = std::move(outputs);
  n.location = "p.yaml:3:1";
  return n;
}

std::string error_of(const Graph& g) {
  try {
    g.validate();
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("graph: topological order puts inputs first and breaks ties by insertion order") {
  Graph g;
  g.add(node("c", {{"in", {output_of("b", "out.txt")}}}));
  g.add(node("a"));
  g.add(node("b", {{"in", {output_of("a", "out.txt"), source("x.png")}}}));
  g.add(node("d"));
  const auto order = g.topological_order();
  std::vector<std::string> ids;
  for (auto i : order) ids.push_back(g.nodes()[i].id);
  CHECK(ids == std::vector<std::string>{"a", "b", "c", "d"});
  CHECK(g.dependencies(g.index_of("b")) == std::vector<std::size_t>{g.index_of("a")});
  CHECK(error_of(g).empty());
}

TEST_CASE("graph: validate names the node, its location and the problem") {
  {
    Graph g;
    g.add(node("b", {{"in", {output_of("a", "out.txt")}}}));
    CHECK(error_of(g) ==
          "p.yaml:3:1: node 'b': input slot 'in' reads from node 'a', which is not in the graph");
  }
  {
    Graph g;
    g.add(node("a"));
    g.add(node("b", {{"in", {output_of("a", "radiance.exr")}}}));
    CHECK(error_of(g) ==
          "p.yaml:3:1: node 'b': input slot 'in' reads output 'radiance.exr' of "
          "node 'a', which declares no such output");
  }
  {
    Graph g;
    g.add(node("a", {}, {"x.exr", "x.exr"}));
    CHECK(error_of(g) == "p.yaml:3:1: node 'a': output 'x.exr' is declared twice");
  }
  {
    Graph g;
    g.add(node("a", {}, {"../x.exr"}));
    CHECK(error_of(g).find("is not a plain file name") != std::string::npos);
  }
  {
    Graph g;
    Node n = node("a");
    n.params = {{"sigma", std::numeric_limits<double>::quiet_NaN()}};
    g.add(n);
    CHECK(error_of(g).find("params hold NaN or Inf") != std::string::npos);
  }
  {
    Graph g;
    g.add(node("a"));
    g.publish("a", "out.txt", "../escape.txt");
    CHECK(error_of(g) ==
          "p.yaml:3:1: node 'a': publication destination '../escape.txt' must not contain '..'");
  }
  {
    Graph g;
    g.add(node("a"));
    g.add(node("b"));
    g.publish("a", "out.txt", "same.txt");
    g.publish("b", "out.txt", "same.txt");
    CHECK(error_of(g) == "p.yaml:3:1: node 'b': two outputs are published to 'same.txt'");
  }
  {
    Graph g;
    g.add(node("a", {{"in", {output_of("b", "out.txt")}}}));
    g.add(node("b", {{"in", {output_of("a", "out.txt")}}}));
    g.add(node("c"));
    CHECK(error_of(g) == "the stage graph has a cycle through nodes 'a', 'b'");
  }
  Graph g;
  g.add(node("a"));
  CHECK_THROWS_AS(g.add(node("a")), std::invalid_argument);
}

TEST_CASE("graph: dot and text name every node and edge") {
  Graph g;
  g.add(node("hdr/c1", {{"brackets", {source("c1/0.png"), source("c1/1.png")}}}));
  g.add(node("probe/c1", {{"radiance", {output_of("hdr/c1", "out.txt")}}}));
  const std::string dot = g.to_dot();
  CHECK(dot.rfind("digraph relight {", 0) == 0);
  CHECK(dot.find("n0 -> n1 [label=\"radiance\"]") != std::string::npos);
  CHECK(dot.find("\"src:c1/0.png\" -> n0 [label=\"brackets\"]") != std::string::npos);
  CHECK(g.to_text() ==
        "hdr/c1 (toy) -> out.txt\n    brackets: c1/0.png c1/1.png\n"
        "probe/c1 (toy) -> out.txt\n    radiance: hdr/c1:out.txt\n");
}

TEST_CASE("graph: text abbreviates long slots") {
  Graph g;
  std::vector<InputRef> refs;
  for (int k = 0; k < 8; ++k) refs.push_back(source("img/" + std::to_string(k) + ".png"));
  g.add(node("stack", {{"images", refs}}));
  CHECK(g.to_text() ==
        "stack (toy) -> out.txt\n    images: img/0.png img/1.png img/2.png ... img/7.png (8 "
        "inputs)\n");
}

TEST_CASE("hash: xxh3-128 matches the reference value of the empty input") {
  // XXH3_128bits("") from xxHash's own test vectors.
  CHECK(hash_text("") == "99aa06d3014798d86001c324468d497f");
  CHECK(hash_text("a") != hash_text("b"));
  Hasher h1, h2;
  h1.add_field("ab");
  h1.add_field("c");
  h2.add_field("a");
  h2.add_field("bc");
  CHECK(h1.hex() != h2.hex());
}
