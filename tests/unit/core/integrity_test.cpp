// Cache integrity (issue 17, item 1): a cached object whose bytes no longer hash to its name is
// evicted and its node recomputed, never published; --force replaces a damaged object; `verify`
// finds and evicts damaged objects. Damage is done as a disk or a careless user would: one byte
// flipped, or the file cut short, with the modification time kept.
#include <doctest/doctest.h>

#include <fstream>

#include "base/files.h"
#include "core/cache.h"
#include "core/executor.h"
#include "core/verify.h"
#include "executor_fixture.h"

using namespace relight;
using namespace relight::core;
using namespace relight::core::test;
namespace fs = std::filesystem;

namespace {

/// Flips one byte in the middle of `path` (or cuts it to half its size), keeping its mtime.
void damage(const fs::path& path, bool truncate) {
  const auto mtime = fs::last_write_time(path);
  fs::permissions(path, fs::perms::owner_write, fs::perm_options::add);
  const auto size = fs::file_size(path);
  if (truncate) {
    fs::resize_file(path, size / 2);
  } else {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(size / 2));
    const char c = static_cast<char>(f.get());
    f.seekp(static_cast<std::streamoff>(size / 2));
    f.put(static_cast<char>(c ^ 0x20));
  }
  fs::last_write_time(path, mtime);
}

/// The object file holding output `output` of node `id` after run `s`.
fs::path object_of(const Fixture& fx, const RunSummary& s, const std::string& id,
                   const std::string& output) {
  return fx.root / "cache/objects" / result(s, id).outputs.at(output);
}

}  // namespace

TEST_CASE("integrity: a damaged cached object is evicted and its node reruns, never published") {
  for (const bool truncate : {false, true}) {
    CAPTURE(truncate);
    Fixture fx;
    fx.write("a.txt", "hello\n");
    const Graph g = standard_graph(fx.root);
    RunSummary first = fx.run(g);
    const std::string all = fx.read("out/all.txt");
    const fs::path obj = object_of(fx, first, "all", "out.txt");
    damage(obj, truncate);
    fs::remove(fx.root / "out/all.txt");  // so publishing must copy the object again
    RunSummary s = fx.run(g);
    CHECK(s.ok());
    CHECK(fx.runner.runs("all") == 1);
    CHECK(fx.runner.total_runs() == 1);
    CHECK(result(s, "all").reason == Reason::output_damaged);
    CHECK(fx.output.find("warning: node 'all' (concat, pipe.yaml:3:3): its cached output "
                         "'out.txt' was damaged") != std::string::npos);
    CHECK(fx.read("out/all.txt") == all);
    CHECK(object_matches(obj, obj.filename().string()));
    CHECK(verify_cache(fx.root / "cache").empty());
  }
}

TEST_CASE("integrity: a damaged upstream object is recomputed before a dependent reads it") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  const Graph g = standard_graph(fx.root);
  RunSummary first = fx.run(g);
  damage(object_of(fx, first, "src", "out.txt"), false);
  // A new "c" makes "all" run; "up" is cached but reads src, whose object is damaged.
  Shape changed;
  changed.c_text = "m";
  RunSummary s = fx.run(standard_graph(fx.root, changed));
  CHECK(s.ok());
  CHECK(fx.runner.runs("src") == 1);
  CHECK(fx.read("out/all.txt") == "HELLO\n|m");
}

TEST_CASE("integrity: a damaged file inside a folder object is caught") {
  Fixture fx;
  fx.write("a.txt", "one\ntwo\n");
  Graph g;
  g.add(toy("src", "concat", {}, {{"in", {source(fx.root / "a.txt")}}}));
  g.add(toy("lines", "split", {}, {{"in", {output_of("src", "out.txt")}}}, {"lines/"}));
  g.publish("lines", "lines/", "lines");
  RunSummary first = fx.run(g);
  const fs::path folder = object_of(fx, first, "lines", "lines/");
  damage(folder / "1.txt", true);
  fs::remove_all(fx.root / "out/lines");
  RunSummary s = fx.run(g);
  CHECK(s.ok());
  CHECK(fx.runner.runs("lines") == 1);
  CHECK(fx.read("out/lines/1.txt") == "two\n");
}

TEST_CASE("integrity: --force replaces a damaged object instead of keeping it") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  const Graph g = standard_graph(fx.root);
  RunSummary first = fx.run(g);
  const fs::path obj = object_of(fx, first, "up", "out.txt");
  damage(obj, true);
  ExecutorOptions o = fx.options();
  o.force = {"up"};
  RunSummary s = fx.run(g, o);
  CHECK(s.ok());
  CHECK(object_matches(obj, obj.filename().string()));
  CHECK(read_file_text(obj) == "HELLO\n");
}

TEST_CASE("integrity: verify rehashes every object, evicts the damaged one and names its node") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  const Graph g = standard_graph(fx.root);
  RunSummary first = fx.run(g);
  VerifyReport clean = verify_and_evict(fx.root / "cache", 0);
  CHECK(clean.damaged == 0);
  CHECK(clean.objects_checked >= 6);
  CHECK(clean.bytes > 0);
  damage(object_of(fx, first, "len", "out.txt"), false);
  VerifyReport r = verify_and_evict(fx.root / "cache", 0);
  CHECK(r.objects_checked == clean.objects_checked);
  CHECK(r.damaged == 1);
  CHECK(r.evicted == 1);
  REQUIRE(r.warnings.size() == 1);
  CHECK(r.warnings[0].find("node 'len' (length): cached output 'out.txt'") != std::string::npos);
  CHECK(r.warnings[0].find("is damaged") != std::string::npos);
  CHECK(r.summary_line().find("1 damaged, 1 evicted") != std::string::npos);
  CHECK_FALSE(fs::exists(object_of(fx, first, "len", "out.txt")));
  RunSummary s = fx.run(g);
  CHECK(s.ok());
  CHECK(result(s, "len").reason == Reason::output_missing);
  CHECK(verify_and_evict(fx.root / "cache", 0).damaged == 0);
}
