// Executor and cache behaviour on toy stages (tests/exec/toy_stages.h), against a real cache in
// a temporary folder. Runs are counted by the runner, so "reruns exactly X" is asserted on what
// actually executed, not on what the executor says.
#include "core/executor.h"

#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>

#include "../../exec/toy_stages.h"
#include "base/error.h"
#include "base/files.h"
#include "core/cache.h"
#include "executor_fixture.h"

using namespace relight;
using namespace relight::core;
using namespace relight::core::test;
namespace fs = std::filesystem;

namespace {

void set_mtime_past(const fs::path& p, int seconds_ago) {
  fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::seconds(seconds_ago));
}

}  // namespace

TEST_CASE("executor: first run runs everything, second says no work to do") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  const Graph g = standard_graph(fx.root);
  RunSummary s = fx.run(g);
  CHECK(s.ok());
  CHECK(fx.runner.total_runs() == 7);
  CHECK(s.ran == 7);
  CHECK(s.cached == 0);
  CHECK(fx.read("out/all.txt") == "HELLO\n|k");
  CHECK(fx.read("out/sub/tail.txt") == "6\n");
  CHECK(fx.output.find("] upper up ") != std::string::npos);
  s = fx.run(g);
  CHECK(fx.runner.total_runs() == 0);
  CHECK(s.ran == 0);
  CHECK(s.cached == 7);
  CHECK(fx.output.find("no work to do.\nran 0 of 7 nodes (7 cached) in ") != std::string::npos);
  CHECK(verify_cache(fx.root / "cache").empty());
  const auto run_json = nlohmann::json::parse(fx.read("out/run.json"));
  CHECK(run_json.at("cached") == 7);
  CHECK(run_json.at("nodes").size() == 7);
}

TEST_CASE("executor: changing one parameter reruns exactly the downstream nodes") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  fx.run(standard_graph(fx.root));
  Shape shape;
  shape.c_text = "z";
  RunSummary s = fx.run(standard_graph(fx.root, shape));
  CHECK(fx.runner.total_runs() == 2);
  CHECK(fx.runner.runs("c") == 1);
  CHECK(fx.runner.runs("all") == 1);
  CHECK(s.ran == 2);
  CHECK(s.cached == 5);
  CHECK(result(s, "c").reason == Reason::params_changed);
  CHECK(result(s, "c").detail == "text: \"k\" -> \"z\"");
  CHECK(result(s, "all").reason == Reason::input_changed);
  CHECK(result(s, "all").detail == "slot 'a': c:out.txt");
  CHECK(fx.read("out/all.txt") == "HELLO\n|z");
  CHECK(fx.output.find("ran 2 of 7 nodes (5 cached) in ") != std::string::npos);
}

TEST_CASE("executor: touching a source without changing its bytes reruns nothing") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  const Graph g = standard_graph(fx.root);
  fx.run(g);
  fs::last_write_time(fx.root / "a.txt",
                      fs::last_write_time(fx.root / "a.txt") + std::chrono::seconds(5));
  RunSummary s = fx.run(g);
  CHECK(fx.runner.total_runs() == 0);
  CHECK(s.sources_hashed == 1);  // the stat cache missed, the content hash matched
  CHECK(fx.output.find("no work to do.") != std::string::npos);
}

TEST_CASE("executor: the stat cache avoids rehashing unchanged sources") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  set_mtime_past(fx.root / "a.txt", 60);  // older than the stat cache's racy window
  const Graph g = standard_graph(fx.root);
  CHECK(fx.run(g).sources_hashed == 1);
  CHECK(fx.run(g).sources_hashed == 0);
  // A new mtime (same size) forces a rehash, which sees the new bytes.
  fx.write("a.txt", "jello\n");
  RunSummary s = fx.run(g);
  CHECK(s.sources_hashed == 1);
  CHECK(fx.runner.runs("src") == 1);
}

TEST_CASE("executor: changing a source's bytes reruns only its dependents") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  fx.run(standard_graph(fx.root));
  fx.write("a.txt", "hello world\n");
  RunSummary s = fx.run(standard_graph(fx.root));
  for (const char* id : {"src", "up", "len", "tail", "all"}) CHECK(fx.runner.runs(id) == 1);
  CHECK(fx.runner.runs("c") == 0);
  CHECK(fx.runner.runs("indep") == 0);
  CHECK(result(s, "src").reason == Reason::input_changed);
  CHECK(result(s, "src").detail.find("slot 'in': ") == 0);
  CHECK(fx.read("out/sub/tail.txt") == "12\n");
}

TEST_CASE("executor: an output identical to the cached one stops propagation") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  fx.run(standard_graph(fx.root));
  fx.write("a.txt", "jello\n");  // same length: len's output bytes do not change
  RunSummary s = fx.run(standard_graph(fx.root));
  CHECK(fx.runner.runs("src") == 1);
  CHECK(fx.runner.runs("len") == 1);
  CHECK(fx.runner.runs("up") == 1);
  CHECK(fx.runner.runs("tail") == 0);
  CHECK(result(s, "tail").state == NodeState::cached);
  CHECK(fx.runner.runs("all") == 1);
  CHECK(fx.read("out/all.txt") == "JELLO\n|k");
}

TEST_CASE("executor: after a failing node, independent nodes finish and the rerun resumes") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  Shape broken;
  broken.c_kind = "fail";
  RunSummary s = fx.run(standard_graph(fx.root, broken));
  CHECK_FALSE(s.ok());
  CHECK(s.failed == 1);
  CHECK(s.skipped == 1);
  CHECK(result(s, "c").state == NodeState::failed);
  CHECK(result(s, "c").error == "no light found");
  CHECK(result(s, "all").state == NodeState::skipped);
  CHECK(result(s, "all").error == "an input comes from node 'c', which failed");
  for (const char* id : {"src", "up", "len", "tail", "indep"})
    CHECK(result(s, id).state == NodeState::ran);
  CHECK(fx.output.find("FAILED: fail c (pipe.yaml:1:3)\nno light found\n") != std::string::npos);
  CHECK(fx.output.find("1 node failed: c; 1 skipped because an input failed: all\n"
                       "ran 6 of 7 nodes (0 cached) in ") != std::string::npos);
  CHECK(verify_cache(fx.root / "cache").empty());
  // A failed run publishes nothing (not even the outputs of nodes that ran), only its record.
  CHECK_FALSE(fs::exists(fx.root / "out/all.txt"));
  CHECK_FALSE(fs::exists(fx.root / "out/sub/tail.txt"));
  CHECK_FALSE(fs::exists(fx.root / "out/run.json"));
  CHECK(nlohmann::json::parse(fx.read("out/run.failed.json")).at("failed") == 1);

  s = fx.run(standard_graph(fx.root));
  CHECK(s.ok());
  CHECK(fx.runner.total_runs() == 2);
  CHECK(fx.runner.runs("c") == 1);
  CHECK(fx.runner.runs("all") == 1);
  CHECK(fx.read("out/all.txt") == "HELLO\n|k");
  CHECK(fx.read("out/sub/tail.txt") == "6\n");
  CHECK_FALSE(fs::exists(fx.root / "out/run.failed.json"));  // a good run removes it
}

TEST_CASE("executor: a failed run leaves earlier published outputs and the cache intact") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  fx.run(standard_graph(fx.root));
  Shape broken;
  broken.c_kind = "fail";
  const std::string run_json = fx.read("out/run.json");
  const std::string tail = fx.read("out/sub/tail.txt");
  // The broken run also changes the source, so "tail" reruns with new bytes: still not published.
  fx.write("a.txt", "hello, world\n");
  CHECK_FALSE(fx.run(standard_graph(fx.root, broken)).ok());
  CHECK(fx.output.find("left as they were") != std::string::npos);
  CHECK(fx.read("out/all.txt") == "HELLO\n|k");
  CHECK(fx.read("out/sub/tail.txt") == tail);
  CHECK(fx.read("out/run.json") == run_json);
  CHECK(verify_cache(fx.root / "cache").empty());
  fx.write("a.txt", "hello\n");
  // The good graph is still entirely cached.
  CHECK(fx.run(standard_graph(fx.root)).cached == 7);
}

TEST_CASE("executor: --jobs 1 and --jobs 2 give identical outputs") {
  Fixture fx;
  auto graph = [&] {
    Graph g;
    std::vector<InputRef> parts;
    for (int k = 0; k < 6; ++k) {
      const std::string id = "s" + std::to_string(k);
      g.add(toy(id, "sleep", {{"ms", 20 + 7 * (k % 3)}, {"text", id + ";"}}));
      g.add(toy("u" + std::to_string(k), "upper", {}, {{"in", {output_of(id, "out.txt")}}}));
      parts.push_back(output_of("u" + std::to_string(k), "out.txt"));
    }
    g.add(toy("join", "concat", {}, {{"parts", parts}}));
    g.add(toy("lines", "split", {}, {{"in", {output_of("join", "out.txt")}}}, {"lines/"}));
    g.publish("join", "out.txt", "join.txt");
    g.publish("lines", "lines/", "lines");
    return g;
  };
  const Graph g = graph();
  ExecutorOptions o1 = fx.options();
  o1.jobs = 1;
  o1.cache_dir = fx.root / "cache1";
  o1.out_dir = fx.root / "out1";
  ExecutorOptions o2 = o1;
  o2.jobs = 2;
  o2.cache_dir = fx.root / "cache2";
  o2.out_dir = fx.root / "out2";
  const RunSummary s1 = fx.run(g, o1);
  const RunSummary s2 = fx.run(g, o2);
  REQUIRE(s1.ok());
  REQUIRE(s2.ok());
  REQUIRE(s1.nodes.size() == s2.nodes.size());
  for (std::size_t i = 0; i < s1.nodes.size(); ++i) {
    CHECK(s1.nodes[i].id == s2.nodes[i].id);
    CHECK(s1.nodes[i].key == s2.nodes[i].key);
    CHECK(s1.nodes[i].outputs == s2.nodes[i].outputs);
  }
  CHECK(fx.read("out1/join.txt") == "S0;S1;S2;S3;S4;S5;");
  CHECK(fx.read("out1/join.txt") == fx.read("out2/join.txt"));
  CHECK(fx.read("out2/lines/0.txt") == "S0;S1;S2;S3;S4;S5;\n");
}

TEST_CASE("executor: dry run gives the reason for each of the five causes") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  // new
  RunSummary p = fx.plan(standard_graph(fx.root));
  CHECK(p.would_run == 7);
  for (const auto& r : p.nodes) CHECK(r.reason == Reason::new_node);
  CHECK(!fs::exists(fx.root / "cache"));  // planning never writes
  fx.run(standard_graph(fx.root));
  CHECK(fx.plan(standard_graph(fx.root)).would_run == 0);

  // params changed
  Shape shape;
  shape.c_text = "z";
  p = fx.plan(standard_graph(fx.root, shape));
  CHECK(result(p, "c").state == NodeState::would_run);
  CHECK(result(p, "c").reason == Reason::params_changed);
  CHECK(result(p, "c").detail == "text: \"k\" -> \"z\"");
  CHECK(result(p, "all").state == NodeState::maybe_run);
  CHECK(p.would_run == 2);

  // stage version changed
  shape = {};
  shape.up_version = 2;
  p = fx.plan(standard_graph(fx.root, shape));
  CHECK(result(p, "up").reason == Reason::version_changed);
  CHECK(result(p, "up").detail == "upper version 1 -> 2");

  // input changed
  fx.write("a.txt", "jello\n");
  p = fx.plan(standard_graph(fx.root));
  CHECK(result(p, "src").reason == Reason::input_changed);
  CHECK(result(p, "src").detail == "slot 'in': " + (fx.root / "a.txt").string());
  CHECK(result(p, "indep").state == NodeState::cached);
  fx.write("a.txt", "hello\n");

  // output missing
  const std::string object = result(p, "indep").outputs.at("out.txt");
  fs::remove(fx.root / "cache/objects" / object);
  p = fx.plan(standard_graph(fx.root));
  CHECK(result(p, "indep").reason == Reason::output_missing);
  CHECK(result(p, "indep").detail == "output 'out.txt' (object " + object + ")");
  CHECK(p.would_run == 1);

  std::FILE* f = std::tmpfile();
  print_plan(p, f);
  CHECK(Fixture::slurp(f) == "would run constant indep: output missing (output 'out.txt' (object " +
                                 object +
                                 "))  [pipe.yaml:5:3]\nwould run 1 of 7 nodes (6 cached)\n");
  // The run repairs it.
  fx.run(standard_graph(fx.root));
  CHECK(fx.runner.total_runs() == 1);
  CHECK(fx.runner.runs("indep") == 1);
}

TEST_CASE("executor: --force reruns a stage kind, identical bytes keep dependents cached") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  fx.run(standard_graph(fx.root));
  ExecutorOptions o = fx.options();
  o.force = {"length"};
  RunSummary s = fx.run(standard_graph(fx.root), o);
  CHECK(fx.runner.total_runs() == 1);
  CHECK(result(s, "len").reason == Reason::forced);
  CHECK(result(s, "len").detail == "--force length");
}

TEST_CASE("executor: --node runs one node from the cache") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  const Graph g = standard_graph(fx.root);
  ExecutorOptions o = fx.options();
  o.only_node = "up";
  try {
    fx.run(g, o);
    FAIL("expected an error");
  } catch (const UserError& e) {
    CHECK(std::string(e.what()) ==
          "--node up: it reads node 'src', which is not in the cache (new); run that node first");
  }
  o.only_node = "src";
  RunSummary s = fx.run(g, o);
  CHECK(fx.runner.total_runs() == 1);
  CHECK(s.total == 1);
  CHECK(s.ran == 1);
  o.only_node = "up";
  s = fx.run(g, o);
  CHECK(fx.runner.total_runs() == 1);
  CHECK(fx.runner.runs("up") == 1);
  CHECK(fx.output.find("ran 1 of 1 nodes (0 cached) in ") != std::string::npos);
  o.only_node = "nope";
  CHECK_THROWS_WITH_AS(fx.run(g, o), "--node: no node 'nope' in the graph", UserError);
  o.only_node = "upp";
  CHECK_THROWS_WITH_AS(fx.run(g, o), "--node: no node 'upp' in the graph, did you mean 'up'?",
                       UserError);
  // The full run reuses what --node produced.
  s = fx.run(g);
  CHECK(fx.runner.runs("src") == 0);
  CHECK(fx.runner.runs("up") == 0);
  CHECK(s.cached == 2);
}

TEST_CASE("executor: a stage that does not write a declared output fails the node") {
  Fixture fx;
  Graph g;
  g.add(toy("c", "constant", {{"text", "x"}}, {}, {"a.txt", "b.txt"}));
  RunSummary s = fx.run(g);
  CHECK(s.failed == 1);
  CHECK(result(s, "c").error == "the stage did not write its declared output 'b.txt'");
  CHECK(verify_cache(fx.root / "cache").empty());
  CHECK(fs::is_empty(fx.root / "cache/nodes"));
}

TEST_CASE("executor: a missing source file fails its node, naming the file") {
  Fixture fx;
  RunSummary s = fx.run(standard_graph(fx.root));
  CHECK(result(s, "src").state == NodeState::failed);
  CHECK(result(s, "src").error == (fx.root / "a.txt").string() + ": source file is missing");
  CHECK(result(s, "indep").state == NodeState::ran);
}

TEST_CASE("clean: drops superseded objects and keeps the current results") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  fx.run(standard_graph(fx.root));
  Shape shape;
  shape.c_text = "z";
  fx.run(standard_graph(fx.root, shape));
  const CleanReport r = clean_cache(fx.root / "cache", 0);
  CHECK(r.objects_removed == 2);  // the old outputs of c and all
  CHECK(r.records_removed == 2);
  CHECK(r.bytes_freed == std::string("k").size() + std::string("HELLO\n|k").size());
  CHECK(verify_cache(fx.root / "cache").empty());
  fx.run(standard_graph(fx.root, shape));
  CHECK(fx.runner.total_runs() == 0);
  CHECK(clean_cache(fx.root / "nothing-here", 0).objects_removed == 0);
  fs::create_directories(fx.root / "project");
  fx.write("project/keep.txt", "x");
  CHECK_THROWS_WITH_AS(clean_cache(fx.root / "project", 0),
                       ((fx.root / "project").string() +
                        ": not a relight cache (no CACHEDIR.TAG); nothing was removed")
                           .c_str(),
                       UserError);
}

TEST_CASE("cache: a second run on a locked cache fails after its timeout, naming the lock") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  Cache holder(fx.root / "cache", nullptr);
  holder.create();
  holder.lock(0, nullptr);
  ExecutorOptions o = fx.options();
  o.lock_timeout_seconds = 0.2;
  try {
    fx.run(standard_graph(fx.root), o);
    FAIL("expected a lock error");
  } catch (const UserError& e) {
    const std::string msg = e.what();
    CHECK(msg.find((fx.root / "cache/lock").string() +
                   ": the cache is locked by another run (pid ") == 0);
    CHECK(msg.find("--lock-timeout") != std::string::npos);
  }
}

TEST_CASE("cache: refuses a non-empty folder that is not a cache") {
  Fixture fx;
  fx.write("proj/main.cpp", "int main() {}");
  ExecutorOptions o = fx.options();
  o.cache_dir = fx.root / "proj";
  CHECK_THROWS_AS(fx.run(standard_graph(fx.root), o), UserError);
  CHECK(!fs::exists(fx.root / "proj/objects"));
}

TEST_CASE("cache: verify reports an object whose bytes do not match its name") {
  Fixture fx;
  fx.write("a.txt", "hello\n");
  RunSummary s = fx.run(standard_graph(fx.root));
  const fs::path object = fx.root / "cache/objects" / result(s, "up").outputs.at("out.txt");
  fs::permissions(object, fs::perms::owner_write, fs::perm_options::add);
  write_file_atomic(object, "tampered");
  const auto problems = verify_cache(fx.root / "cache");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].find("holds bytes hashing to") != std::string::npos);
}
