// `relight-pipeline dag PIPELINE.yaml --capture CAPTURE.yaml [--format dot|text]`: prints the
// planned stage graph (Graphviz DOT, or one line per node with its inputs).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/app.h"
#include "cli/runner.h"

namespace relight::cli {

void add_dag_verb(CLI::App& app, int& exit_code) {
  struct Options {
    std::string pipeline, capture, format = "dot";
    std::vector<std::string> overrides;
  };
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "dag",
      "Print the stage graph a run would use: Graphviz DOT (pipe into 'dot -Tsvg') or text.");
  verb->add_option("pipeline", o->pipeline, "Pipeline manifest (YAML)")->required();
  verb->add_option("--capture", o->capture, "Capture manifest (YAML)")->required();
  verb->add_option("--format", o->format, "dot (default) or text")
      ->check(CLI::IsMember({"dot", "text"}));
  verb->add_option("--set", o->overrides, "Override a pipeline value: key.path=value")
      ->allow_extra_args(false);
  verb->callback([o, &exit_code] {
    LoadedPipeline loaded = load_and_plan(o->pipeline, o->capture, o->overrides);
    const core::Graph& g = loaded.plan.graph;
    std::fputs((o->format == "dot" ? g.to_dot() : g.to_text()).c_str(), stdout);
    std::fflush(stdout);
    exit_code = 0;
  });
}

}  // namespace relight::cli
