// `relight-pipeline export PIPELINE.yaml --capture CAPTURE.yaml [--capture ...] --format
// snakemake > Snakefile`: the stage graphs of one pipeline on several captures as a Snakefile,
// one rule per node calling `relight-pipeline run ... --node ID` against one shared cache.
//
// How Snakemake's up-to-date checks are made to agree with the cache:
//   - each node's outputs are materialised by `run --node` at CACHE/snakemake/<capture>/<id>/
//     (hard links to the cache objects); those paths are the rule's outputs and the inputs of
//     the rules that read them, beside the node's source files;
//   - each rule also reads CACHE/snakemake/<capture>/<id>/.params, the node's declaration
//     (kind, version, params, input refs: core::node_declaration), rewritten only when it
//     changes, so a param change reruns exactly that node and what depends on it. The Snakefile
//     refreshes these files each time Snakemake reads it (`export --refresh-params`), so an
//     edit of a value in the pipeline or capture manifest needs no new export; an edit that
//     changes the graph's shape is refused there with "export the workflow again".
//   - a final rule per capture runs the whole graph (all cached by then) to publish the outputs
//     and run.json exactly as a native `run` does; `rule all` asks for every capture's run.json.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "cli/app.h"
#include "plan/builder.h"
#include "plan/plan.h"
#include "cli/runner.h"
#include "core/cache.h"
#include "core/executor.h"
#include "core/hash.h"
#include "stages/stage.h"

namespace relight::cli {

namespace fs = std::filesystem;

namespace {

/// One capture of the export: its manifest, plan and the names used in the Snakefile.
struct ExportedCapture {
  fs::path manifest;  ///< absolute
  LoadedPipeline loaded;
  std::string prefix;  ///< unique, [A-Za-z0-9_]
  fs::path out;        ///< absolute publication folder
  fs::path materialise;
};

/// A Python string literal (double quotes) holding `text`.
std::string py(const std::string& text) {
  std::string s = "\"";
  for (unsigned char c : text) {
    if (c == '\\' || c == '"') {
      s += '\\';
      s += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      s += fmt::format("\\x{:02x}", c);
    } else {
      s += static_cast<char>(c);
    }
  }
  return s + "\"";
}

/// `text` with every character outside [A-Za-z0-9_] replaced by '_'.
std::string identifier(const std::string& text) {
  std::string s;
  for (char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    s += ok ? c : '_';
  }
  return s.empty() ? "_" : s;
}

/// A path Snakemake can name as a rule's file: no braces (they would be wildcards), no
/// newline.
std::string snakemake_file(const fs::path& path, const std::string& what) {
  const std::string s = path.string();
  if (s.find_first_of("{}\n\r") != std::string::npos)
    fail(
        "{}: {} holds '{{', '}}' or a line break, which Snakemake reads as wildcards or cannot "
        "name; rename or move it",
        s, what);
  return s;
}

/// Absolute path of this executable (the Snakefile calls it).
fs::path self_path() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) fail("cannot find the path of relight-pipeline (/proc/self/exe): {}", ec.message());
  return p;
}

/// Hash of everything the Snakefile bakes in: captures, node ids, outputs, input refs and
/// publications (not params or versions: those live in the .params files).
std::string structure_hash(const std::vector<ExportedCapture>& captures) {
  core::Hasher h;
  h.add_field("relight-snakemake-structure-v1");
  for (const auto& c : captures) {
    h.add_field(c.prefix);
    h.add_field(c.manifest.string());
    const core::Graph& g = c.loaded.plan.graph;
    h.add_u64(g.nodes().size());
    for (const auto& n : g.nodes()) {
      h.add_field(n.id);
      h.add_u64(n.outputs.size());
      for (const auto& o : n.outputs) h.add_field(o);
      h.add_u64(n.inputs.size());
      for (const auto& slot : n.inputs) {
        h.add_field(slot.name);
        h.add_u64(slot.refs.size());
        for (const auto& ref : slot.refs) {
          if (const auto* src = std::get_if<core::SourceRef>(&ref))
            h.add_field("file:" + fs::absolute(src->path).lexically_normal().string());
          else
            h.add_field("node:" + core::describe(ref));
        }
      }
    }
    h.add_u64(g.publications().size());
    for (const auto& p : g.publications()) {
      h.add_field(p.from.node);
      h.add_field(p.from.output);
      h.add_field(p.to.string());
    }
  }
  return h.hex();
}

/// Writes every node's .params file whose content differs (keeping the mtime of the rest).
/// Returns how many were written.
int write_params(const std::vector<ExportedCapture>& captures) {
  int written = 0;
  for (const auto& c : captures)
    for (const auto& n : c.loaded.plan.graph.nodes()) {
      const fs::path path = core::materialised_path(c.materialise, n.id, ".params");
      const std::string text = core::node_declaration(n);
      std::error_code ec;
      if (fs::is_regular_file(path, ec) && read_file_text(path) == text) continue;
      write_file_atomic(path, text);
      ++written;
    }
  return written;
}

/// Fails when a materialised output or .params file would lie inside another node's output
/// (node ids nest as folders).
void check_paths(const ExportedCapture& c) {
  std::map<fs::path, std::string> outputs;  // path -> node id
  std::vector<std::pair<fs::path, std::string>> all;
  for (const auto& n : c.loaded.plan.graph.nodes()) {
    all.emplace_back(core::materialised_path(c.materialise, n.id, ".params"), n.id);
    for (const auto& o : n.outputs) {
      outputs[core::materialised_path(c.materialise, n.id, o)] = n.id;
      all.emplace_back(core::materialised_path(c.materialise, n.id, o), n.id);
    }
  }
  for (const auto& [path, id] : all)
    for (fs::path up = path.parent_path(); up != c.materialise && up.has_relative_path();
         up = up.parent_path())
      if (auto it = outputs.find(up); it != outputs.end())
        fail(
            "{}: node '{}' would place {} inside output {} of node '{}' (node ids nest as "
            "folders); this graph cannot be exported",
            c.manifest.string(), id, path.string(), up.string(), it->second);
}

struct Rule {
  std::string name;
  std::vector<std::string> inputs, outputs;  // Python expressions
  std::string node;                          // params: node
  std::string shell;
};

void print_rule(std::FILE* out, const Rule& r) {
  std::fprintf(out, "\nrule %s:\n", r.name.c_str());
  auto list = [&](const char* what, const std::vector<std::string>& items) {
    if (items.empty()) return;
    std::fprintf(out, "    %s:\n", what);
    for (const auto& i : items) std::fprintf(out, "        %s,\n", i.c_str());
  };
  list("input", r.inputs);
  list("output", r.outputs);
  if (!r.node.empty()) std::fprintf(out, "    params:\n        node=%s,\n", py(r.node).c_str());
  std::fprintf(out, "    shell:\n        %s\n", py(r.shell).c_str());
}

void print_snakefile(std::FILE* out, const std::vector<ExportedCapture>& captures,
                     const fs::path& pipeline, const fs::path& cache, const fs::path& out_base,
                     const std::vector<std::string>& overrides, const std::string& structure) {
  const std::string self = self_path().string();
  std::fprintf(out,
               "# Snakefile written by `relight-pipeline export` (relight-pipeline %s): one rule "
               "per stage node,\n"
               "# each running `relight-pipeline run ... --node ID` against the shared cache "
               "below.\n"
               "# Run it with `snakemake --cores N` (or a cluster executor profile). Values "
               "changed in the\n"
               "# pipeline or capture manifests are picked up when Snakemake reads this file; "
               "a change of the\n"
               "# graph's shape (other env maps, images, stages) needs a new export.\n\n"
               "import subprocess\nimport sys\n\n",
               RELIGHT_VERSION);
  std::fprintf(out, "RELIGHT = %s\nPIPELINE = %s\nCACHE = %s\nOUT = %s\n", py(self).c_str(),
               py(pipeline.string()).c_str(), py(cache.string()).c_str(),
               py(out_base.string()).c_str());
  std::string sets = "SETS = [";
  for (const auto& o : overrides) sets += py("--set") + ", " + py(o) + ", ";
  std::fprintf(out, "%s]\n", sets.c_str());
  for (const auto& c : captures)
    std::fprintf(out, "CAPTURE_%s = %s\nMATERIALISE_%s = %s\nOUT_%s = %s\n", c.prefix.c_str(),
                 py(c.manifest.string()).c_str(), c.prefix.c_str(),
                 py(c.materialise.string()).c_str(), c.prefix.c_str(), py(c.out.string()).c_str());
  std::string captures_args;
  for (const auto& c : captures) captures_args += "\"--capture\", CAPTURE_" + c.prefix + ", ";
  std::fprintf(out,
               "\n# Rewrite each node's .params file whose declaration changed (and only those),"
               " once per\n"
               "# Snakemake invocation (not in the jobs it starts).\n"
               "if not any(a.startswith(\"--mode\") for a in sys.argv):\n"
               "    if subprocess.run([RELIGHT, \"export\", PIPELINE, %s\"--cache\", CACHE, "
               "\"--out\", OUT, *SETS,\n"
               "                       \"--format\", \"snakemake\", \"--refresh-params\", %s])"
               ".returncode != 0:\n"
               "        raise SystemExit(1)\n",
               captures_args.c_str(), py(structure).c_str());

  std::fprintf(out, "\nlocalrules: all");
  for (const auto& c : captures) std::fprintf(out, ", publish_%s", c.prefix.c_str());
  std::fprintf(out, "\n");
  std::fprintf(out, "\nrule all:\n    input:\n");
  for (const auto& c : captures)
    std::fprintf(out, "        OUT_%s + \"/run.json\",\n", c.prefix.c_str());

  std::set<std::string> names = {"all"};
  for (const auto& c : captures) names.insert("publish_" + c.prefix);
  for (const auto& c : captures) {
    const core::Graph& g = c.loaded.plan.graph;
    const std::string run = "{RELIGHT:q} run {PIPELINE:q} --capture {CAPTURE_" + c.prefix +
                            ":q} --cache {CACHE:q} {SETS:q}";
    std::vector<std::string> every_output;
    for (std::size_t i : g.topological_order()) {
      const core::Node& n = g.nodes()[i];
      Rule r;
      std::string name = "n_" + c.prefix + "__" + identifier(n.id);
      for (int k = 2; names.count(name) != 0; ++k)
        name = "n_" + c.prefix + "__" + identifier(n.id) + "_" + std::to_string(k);
      names.insert(name);
      r.name = name;
      r.node = n.id;
      std::set<std::string> seen;
      auto add_input = [&](const std::string& path) {
        if (seen.insert(path).second) r.inputs.push_back(py(path));
      };
      add_input(snakemake_file(core::materialised_path(c.materialise, n.id, ".params"),
                               "the cache folder"));
      for (const auto& slot : n.inputs)
        for (const auto& ref : slot.refs) {
          if (const auto* src = std::get_if<core::SourceRef>(&ref)) {
            add_input(snakemake_file(fs::absolute(src->path).lexically_normal(),
                                     "input file of node '" + n.id + "'"));
          } else {
            const auto& o = std::get<core::NodeOutputRef>(ref);
            add_input(snakemake_file(core::materialised_path(c.materialise, o.node, o.output),
                                     "the cache folder"));
          }
        }
      for (const auto& o : n.outputs) {
        const std::string path =
            py(snakemake_file(core::materialised_path(c.materialise, n.id, o), "the cache folder"));
        every_output.push_back(path);
        // A folder output (frames, the background table) is a directory() output; the
        // declaration says which it is (its file name ends in '/').
        const std::string_view file = plan::declared_output(n, o).file;
        const bool folder = !file.empty() && file.back() == '/';
        r.outputs.push_back(folder ? "directory(" + path + ")" : path);
      }
      r.shell = run + " --node {params.node:q} --materialise {MATERIALISE_" + c.prefix + ":q}";
      print_rule(out, r);
    }
    Rule publish;
    publish.name = "publish_" + c.prefix;
    publish.inputs = every_output;
    publish.outputs = {"OUT_" + c.prefix + " + \"/run.json\""};
    publish.shell = run + " --out {OUT_" + c.prefix + ":q} --lock-timeout 86400";
    print_rule(out, publish);
  }
}

}  // namespace

void add_export_verb(CLI::App& app, int& exit_code) {
  if (!plan::have_pipeline_planners()) return;
  struct Options {
    std::string pipeline, format, cache, out = "out", refresh;
    std::vector<std::string> captures, overrides;
  };
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "export",
      "Write the stage graphs of a pipeline on one or more captures as a workflow for another "
      "engine: --format snakemake prints a Snakefile with one rule per node (each runs "
      "'run --node ID' against the shared --cache), so Snakemake runs them locally or on a "
      "cluster and reruns what the cache would.");
  verb->add_option("pipeline", o->pipeline, "Pipeline manifest (YAML)")->required();
  verb->add_option("--capture", o->captures, "Capture manifest (YAML); repeat for several")
      ->required()
      ->allow_extra_args(false);
  verb->add_option("--format", o->format, "Workflow format: snakemake")
      ->required()
      ->check(CLI::IsMember({"snakemake"}));
  verb->add_option("--cache", o->cache,
                   "Shared cache folder, the same absolute path on every machine (default: "
                   "$RELIGHT_CACHE, else ./.relight-cache)");
  verb->add_option("--out", o->out,
                   "Output folder; each capture publishes to OUT/<capture name> (default: out)");
  verb->add_option("--set", o->overrides,
                   "Override a pipeline value for every capture: key.path=value")
      ->allow_extra_args(false);
  verb->add_option("--refresh-params", o->refresh,
                   "(used by the Snakefile) only rewrite the changed per-node .params files, "
                   "after checking the graph still has the exported shape HASH")
      ->group("");
  verb->callback([o, &exit_code] {
    const fs::path pipeline = fs::absolute(o->pipeline).lexically_normal();
    const fs::path cache = fs::absolute(o->cache.empty() ? default_cache_dir() : fs::path(o->cache))
                               .lexically_normal();
    const fs::path out_base = fs::absolute(o->out).lexically_normal();
    std::vector<ExportedCapture> captures;
    std::map<std::string, int> names;
    for (const auto& c : o->captures) {
      ExportedCapture e;
      e.manifest = fs::absolute(c).lexically_normal();
      e.loaded = load_and_plan(pipeline, e.manifest, o->overrides);
      ++names[e.loaded.capture.name.value];
      captures.push_back(std::move(e));
    }
    std::set<std::string> prefixes;
    std::map<std::string, int> seen;
    for (auto& e : captures) {
      const std::string& name = e.loaded.capture.name.value;
      const int k = ++seen[name];
      // Two captures of one name: the second publishes to OUT/<name>_2 (and so on).
      const std::string folder = names[name] > 1 && k > 1 ? name + "_" + std::to_string(k) : name;
      std::string prefix = identifier(folder);
      for (int j = 2; prefixes.count(prefix) != 0; ++j)
        prefix = identifier(folder) + "_" + std::to_string(j);
      prefixes.insert(prefix);
      e.prefix = prefix;
      e.out = out_base / folder;
      e.materialise = cache / "snakemake" / prefix;
      check_paths(e);
    }
    const std::string structure = structure_hash(captures);
    core::Cache(cache, nullptr).create();  // so `run` accepts the folder the .params are in
    if (!o->refresh.empty()) {
      if (o->refresh != structure)
        fail(
            "{}: the pipeline and captures now plan a graph of another shape than the Snakefile "
            "was exported for (nodes, inputs or outputs changed); export the Snakefile again",
            pipeline.string());
      write_params(captures);
      exit_code = 0;
      return;
    }
    write_params(captures);
    print_snakefile(stdout, captures, pipeline, cache, out_base, o->overrides, structure);
    std::fflush(stdout);
    exit_code = 0;
  });
}

}  // namespace relight::cli
