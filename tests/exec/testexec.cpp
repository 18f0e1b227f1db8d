// relight-testexec: a test-only driver that runs a graph of toy stages (toy_stages.h) with the
// real core Executor and cache, so crash, concurrency and invalidation tests need no images.
//
//   relight-testexec run|status|dag|clean|verify GRAPH.json --cache DIR [--out DIR] [--jobs N]
//       [--dry-run] [--force X] [--node ID] [--lock-timeout S] [--format dot|text] [--no-fsync]
//       [--verify]   (run: check the cache's consistency before and after; exit 3 if not)
//
// GRAPH.json: {"nodes": [{"id", "kind", "version"?, "params"?, "inputs"?: {"slot": [ref...]},
// "outputs": [name...]}], "publish"?: [{"node", "output", "to"}]}; a ref "@node:output" is a
// node output, any other string a source file relative to the graph file's folder.
// Environment (read once here and passed in, never global): RELIGHT_FAULT_KILL_AT=N kills the
// process with SIGKILL at the Nth fault point; RELIGHT_FAULT_LOG=FILE appends each point passed.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "core/executor.h"
#include "toy_stages.h"

namespace {

using namespace relight;

class KillAt : public core::FaultInjector {
 public:
  KillAt(long n, std::string log) : n_(n), log_(std::move(log)) {}
  void at(std::string_view point) override {
    ++count_;
    if (!log_.empty()) {
      std::ofstream f(log_, std::ios::app);
      f << count_ << " " << point << "\n";
    }
    if (n_ > 0 && count_ == n_) std::raise(SIGKILL);
  }

 private:
  long n_;
  long count_ = 0;
  std::string log_;
};

core::Graph load_graph(const std::filesystem::path& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(file));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not valid JSON: {}", file.string(), e.what());
  }
  const auto folder = file.parent_path();
  core::Graph g;
  int index = 0;
  for (const auto& n : j.at("nodes")) {
    core::Node node;
    node.id = n.at("id").get<std::string>();
    node.kind = n.at("kind").get<std::string>();
    node.version = n.value("version", 1);
    node.params = n.value("params", nlohmann::json::object());
    node.outputs = n.value("outputs", std::vector<std::string>{"out.txt"});
    node.location = file.string() + ":nodes[" + std::to_string(index++) + "]";
    if (n.contains("inputs"))
      for (const auto& [slot, refs] : n.at("inputs").items()) {
        core::InputSlot s{slot, {}};
        for (const auto& r : refs) {
          const std::string ref = r.get<std::string>();
          if (!ref.empty() && ref[0] == '@') {
            const auto colon = ref.find(':');
            s.refs.push_back(core::output_of(ref.substr(1, colon - 1), ref.substr(colon + 1)));
          } else {
            s.refs.push_back(core::source(folder / ref));
          }
        }
        node.inputs.push_back(std::move(s));
      }
    g.add(std::move(node));
  }
  if (j.contains("publish"))
    for (const auto& p : j.at("publish"))
      g.publish(p.at("node").get<std::string>(), p.at("output").get<std::string>(),
                p.at("to").get<std::string>());
  return g;
}

int usage() {
  std::fprintf(stderr,
               "usage: relight-testexec run|status|dag|clean|verify GRAPH.json --cache DIR "
               "[--out DIR] [--jobs N] [--dry-run] [--force X] [--node ID] [--lock-timeout S] "
               "[--format dot|text] [--no-fsync] [--verify]\n");
  return 1;
}

int run(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string verb = argv[1];
  std::vector<std::string> positional;
  core::ExecutorOptions opt;
  bool dry = false;
  bool verify = false;  // run: check the cache's consistency before and after the run
  std::string format = "text";
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail("{} needs a value", a);
      return argv[++i];
    };
    if (a == "--cache")
      opt.cache_dir = value();
    else if (a == "--out")
      opt.out_dir = value();
    else if (a == "--jobs")
      opt.jobs = std::stoi(value());
    else if (a == "--dry-run")
      dry = true;
    else if (a == "--force")
      opt.force.insert(value());
    else if (a == "--node")
      opt.only_node = value();
    else if (a == "--lock-timeout")
      opt.lock_timeout_seconds = std::stod(value());
    else if (a == "--format")
      format = value();
    else if (a == "--no-fsync")
      opt.durable = false;
    else if (a == "--verify")
      verify = true;
    else if (!a.empty() && a[0] == '-')
      fail("unknown option '{}'", a);
    else
      positional.push_back(a);
  }
  if (verb == "clean") {
    const auto r = core::clean_cache(opt.cache_dir, opt.lock_timeout_seconds);
    std::printf("removed %d objects and %d node records (%llu bytes)\n", r.objects_removed,
                r.records_removed, static_cast<unsigned long long>(r.bytes_freed));
    return 0;
  }
  if (verb == "verify") {
    const auto problems = core::verify_cache(opt.cache_dir);
    for (const auto& p : problems) std::printf("%s\n", p.c_str());
    if (problems.empty()) std::printf("cache is consistent\n");
    return problems.empty() ? 0 : 1;
  }
  if (positional.size() != 1) return usage();
  const core::Graph graph = load_graph(positional[0]);
  if (verb == "dag") {
    graph.validate();
    std::fputs((format == "dot" ? graph.to_dot() : graph.to_text()).c_str(), stdout);
    return 0;
  }
  const char* kill_at = std::getenv("RELIGHT_FAULT_KILL_AT");
  const char* log = std::getenv("RELIGHT_FAULT_LOG");
  KillAt faults(kill_at != nullptr ? std::atol(kill_at) : 0, log != nullptr ? log : "");
  opt.faults = &faults;
  testexec::ToyRunner runner;
  core::Executor exec(graph, runner, opt);
  if (verb == "status" || (verb == "run" && dry)) {
    core::print_plan(exec.plan(), stdout);
    return 0;
  }
  if (verb != "run") return usage();
  auto check = [&](const char* when) {
    if (!verify) return true;
    const auto problems = core::verify_cache(opt.cache_dir);
    for (const auto& p : problems) std::fprintf(stderr, "inconsistent %s: %s\n", when, p.c_str());
    return problems.empty();
  };
  if (!check("before the run")) return 3;
  const bool ok = exec.run().ok();
  if (!check("after the run")) return 3;
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const relight::UserError& e) {
    std::fprintf(stderr, "relight-testexec: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relight-testexec: internal error: %s\n", e.what());
    return 2;
  }
}
