#pragma once
// Shared by the executor unit tests: a scratch folder with a cache and an output folder, toy
// nodes (tests/exec/toy_stages.h) and the standard 7-node graph.
#include <doctest/doctest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "../../exec/toy_stages.h"
#include "base/files.h"
#include "core/executor.h"

namespace relight::core::test {

namespace fs = std::filesystem;

/// A fresh folder under the system's temporary folder, removed with everything in it.
struct TempDir {
  explicit TempDir(const std::string& prefix = "relight-core-test-") {
    std::random_device rd;
    root = fs::temp_directory_path() / (prefix + std::to_string(rd()));
    fs::create_directories(root);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path root;
};

/// A scratch folder with a cache and an output folder, and a toy runner that counts runs.
class Fixture : public TempDir {
 public:

  void write(const std::string& name, const std::string& text) {
    fs::create_directories((root / name).parent_path());
    std::ofstream(root / name, std::ios::binary) << text;
  }
  std::string read(const std::string& name) const { return read_file_text(root / name); }

  ExecutorOptions options() const {
    ExecutorOptions o;
    o.cache_dir = root / "cache";
    o.out_dir = root / "out";
    o.status_is_tty = false;
    o.lock_timeout_seconds = 0;
    o.durable = false;  // fsync costs ~10 ms here; crash safety is tested by e2e with it on
    return o;
  }

  RunSummary run(const Graph& g, ExecutorOptions o) {
    std::FILE* f = std::tmpfile();
    REQUIRE(f != nullptr);
    o.status_stream = f;
    runner.reset();
    Executor e(g, runner, o);
    RunSummary s = e.run();
    output = slurp(f);
    return s;
  }
  RunSummary run(const Graph& g) { return run(g, options()); }
  RunSummary plan(const Graph& g, ExecutorOptions o) {
    Executor e(g, runner, o);
    return e.plan();
  }
  RunSummary plan(const Graph& g) { return plan(g, options()); }

  static std::string slurp(std::FILE* f) {
    std::rewind(f);
    std::string text;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
    return text;
  }

  testexec::ToyRunner runner;
  std::string output;  ///< status text of the last run
};

inline Node toy(std::string id, std::string kind, nlohmann::json params = nlohmann::json::object(),
         std::vector<InputSlot> inputs = {}, std::vector<std::string> outputs = {"out.txt"}) {
  Node n;
  n.id = std::move(id);
  n.kind = std::move(kind);
  n.version = 1;
  n.params = std::move(params);
  n.inputs = std::move(inputs);
  n.outputs = std::move(outputs);
  n.location = "pipe.yaml:" + std::to_string(n.id.size()) + ":3";
  return n;
}

/// src <- a.txt; up, len <- src; tail <- len; c (constant); all <- up, c; indep (constant).
struct Shape {
  std::string c_text = "k";
  int up_version = 1;
  std::string c_kind = "constant";
};

inline Graph standard_graph(const fs::path& root, const Shape& s = {}) {
  Graph g;
  g.add(toy("src", "concat", {}, {{"in", {source(root / "a.txt")}}}));
  Node up = toy("up", "upper", {}, {{"in", {output_of("src", "out.txt")}}});
  up.version = s.up_version;
  g.add(up);
  g.add(toy("len", "length", {}, {{"in", {output_of("src", "out.txt")}}}));
  g.add(toy("tail", "upper", {}, {{"in", {output_of("len", "out.txt")}}}));
  g.add(toy("c", s.c_kind, {{"text", s.c_text}, {"message", "no light found"}}));
  g.add(toy("all", "concat", {{"sep", "|"}},
            {{"a", {output_of("up", "out.txt"), output_of("c", "out.txt")}}}));
  g.add(toy("indep", "constant", {{"text", "i"}}));
  g.publish("all", "out.txt", "all.txt");
  g.publish("tail", "out.txt", "sub/tail.txt");
  return g;
}

inline const NodeResult& result(const RunSummary& s, const std::string& id) {
  for (const auto& r : s.nodes)
    if (r.id == id) return r;
  FAIL("no node " << id);
  return s.nodes.front();
}

}  // namespace relight::core::test
