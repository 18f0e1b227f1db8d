// What workflow engines rely on (`export`): --node runs materialise their outputs as links to
// the cache objects at DIR/<node id>/<output>, refuse a stale declaration file, and node
// declarations change with params but not with input content. Also: a published folder is
// replaced as a whole.
#include <doctest/doctest.h>

#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <set>
#include <string>

#include "../../exec/toy_stages.h"
#include "base/error.h"
#include "base/files.h"
#include "core/executor.h"
#include "executor_fixture.h"

using namespace relight;
using namespace relight::core;
namespace fs = std::filesystem;

namespace {

struct Scratch : test::TempDir {
  Scratch() : TempDir("relight-materialise-test-") {}

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(root / name, std::ios::binary) << text;
  }
  RunSummary run(const Graph& g, std::optional<std::string> node, bool materialise = true) {
    ExecutorOptions o;
    o.cache_dir = root / "cache";
    o.out_dir = node ? fs::path() : root / "out";
    o.status_is_tty = false;
    o.lock_timeout_seconds = 0;
    o.durable = false;
    o.only_node = std::move(node);
    if (materialise && o.only_node) o.materialise_dir = root / "m";
    std::FILE* f = std::tmpfile();
    REQUIRE(f != nullptr);
    o.status_stream = f;
    Executor e(g, runner, o);
    RunSummary s = e.run();
    std::fclose(f);
    return s;
  }
  testexec::ToyRunner runner;
};

using test::toy;

Graph lines_graph(const fs::path& root, const std::string& sep = "") {
  Graph g;
  g.add(toy("in/src", "concat", {{"sep", sep}}, {{"in", {source(root / "a.txt")}}}));
  g.add(toy("lines", "split", nlohmann::json::object(), {{"in", {output_of("in/src", "out.txt")}}},
            {"lines/"}));
  g.publish("lines", "lines/", "frames/lines");
  return g;
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

}  // namespace

TEST_CASE("materialise: --node places links to the cache objects, kept when unchanged") {
  Scratch s;
  s.write("a.txt", "x\ny\nz\n");
  const Graph g = lines_graph(s.root);
  CHECK(s.run(g, "in/src").ok());
  const fs::path src = s.root / "m" / "in" / "src" / "out.txt";
  REQUIRE(fs::is_symlink(src));
  CHECK(read_file_text(src) == "x\ny\nz\n");
  CHECK(s.run(g, "lines").ok());
  const fs::path lines = s.root / "m" / "lines" / "lines";
  REQUIRE(fs::is_directory(fs::symlink_status(lines)));
  CHECK(names_in(lines) == std::set<std::string>{"0.txt", "1.txt", "2.txt"});
  CHECK(fs::is_symlink(lines / "1.txt"));
  CHECK(read_file_text(lines / "1.txt") == "y\n");
  // Snakemake's flag file stays; an unchanged rerun does not rebuild the folder.
  std::ofstream(lines / ".snakemake_timestamp") << "";
  const auto before = fs::last_write_time(lines);
  CHECK(s.run(g, "lines").ok());
  CHECK(s.runner.runs("lines") == 1);
  CHECK(fs::last_write_time(lines) == before);
  CHECK(names_in(lines).count(".snakemake_timestamp") == 1);
  // Fewer lines: the folder is replaced, the flag file kept, no debris beside it.
  s.write("a.txt", "x\n");
  CHECK(s.run(g, "in/src").ok());
  CHECK(s.run(g, "lines").ok());
  CHECK(names_in(lines) == std::set<std::string>{"0.txt", ".snakemake_timestamp"});
  CHECK(names_in(lines.parent_path()) == std::set<std::string>{"lines"});
}

TEST_CASE("materialise: a declaration file of another plan is refused") {
  Scratch s;
  s.write("a.txt", "x\n");
  const Graph g = lines_graph(s.root);
  const fs::path params = materialised_path(s.root / "m", "in/src", ".params");
  write_file_atomic(params, node_declaration(g.nodes()[0]));
  CHECK(s.run(g, "in/src").ok());
  const Graph other = lines_graph(s.root, "|");
  try {
    s.run(other, "in/src");
    FAIL("expected an error");
  } catch (const UserError& e) {
    CHECK(std::string(e.what()).find("export the workflow again") != std::string::npos);
  }
}

TEST_CASE("materialise: declarations follow params, not input content, ids are checked") {
  Scratch s;
  s.write("a.txt", "x\n");
  const std::string d1 = node_declaration(lines_graph(s.root).nodes()[0]);
  s.write("a.txt", "changed\n");
  CHECK(node_declaration(lines_graph(s.root).nodes()[0]) == d1);
  CHECK(node_declaration(lines_graph(s.root, "|").nodes()[0]) != d1);
  CHECK(node_declaration(lines_graph(s.root).nodes()[1]) != d1);
  CHECK(materialised_path("/m", "a/b", "frames/") == fs::path("/m/a/b/frames"));
  CHECK_THROWS_AS(materialised_path("/m", "a/../b", "x.txt"), UserError);
  CHECK_THROWS_AS(materialised_path("/m", "a//b", "x.txt"), UserError);
}

TEST_CASE("publish: a folder output replaces the published folder's content") {
  Scratch s;
  s.write("a.txt", "x\ny\nz\n");
  const Graph g = lines_graph(s.root);
  CHECK(s.run(g, std::nullopt).ok());
  const fs::path out = s.root / "out" / "frames" / "lines";
  CHECK(names_in(out) == std::set<std::string>{"0.txt", "1.txt", "2.txt"});
  CHECK(!fs::is_symlink(out / "0.txt"));
  s.write("a.txt", "x\n");
  CHECK(s.run(g, std::nullopt).ok());
  CHECK(names_in(out) == std::set<std::string>{"0.txt"});
  CHECK(names_in(out.parent_path()) == std::set<std::string>{"lines"});
}
