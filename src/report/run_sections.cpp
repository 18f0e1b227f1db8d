// The run-wide sections of the run report: header, failed nodes, planner decisions, timings
// and the published outputs.
#include <fmt/format.h>

#include <map>
#include <system_error>
#include <utility>
#include <vector>

#include "report/charts.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/tables.h"

namespace relight::report {

namespace fs = std::filesystem;
using nlohmann::json;

std::string header(const RunResults& run) {
  const json& run_json = run.run();
  std::string s;
  const std::string pipeline = run_json.value("pipeline", std::string("?"));
  const std::string capture = run_json.value("capture", std::string("?"));
  const int total = run_json.value("total", 0), ran = run_json.value("ran", 0),
            cached = run_json.value("cached", 0), failed = run_json.value("failed", 0),
            skipped = run_json.value("skipped", 0);
  const double seconds = run_json.value("seconds", 0.0);
  std::string status, cls;
  if (failed > 0 || skipped > 0) {
    status = fmt::format("FAILED: {} node{} failed, {} skipped", failed, failed == 1 ? "" : "s",
                         skipped);
    cls = "bad";
  } else if (ran == 0) {
    status = "no work to do: every node came from the cache";
    cls = "ok";
  } else {
    status = "ok";
    cls = "ok";
  }
  s += fmt::format("<h1>relight-pipeline run: {}</h1>\n", esc(fs::path(pipeline).stem().string()));
  s += fmt::format("<p id=\"run-status\" class=\"status {}\" data-status=\"{}\">{}</p>\n", cls,
                   cls == "bad" ? "failed" : (ran == 0 ? "no-work" : "ok"), esc(status));
  s += "<table class=\"kv\" id=\"run-summary\">\n";
  s += "<tr><th>pipeline</th><td>" + esc(pipeline) + "</td></tr>\n";
  s += "<tr><th>capture</th><td>" + esc(capture) + "</td></tr>\n";
  s += fmt::format("<tr><th>nodes</th><td>ran {} of {} nodes ({} cached) in {:.1f} s</td></tr>\n",
                   ran, total, cached, seconds);
  if (run_json.contains("overrides") && run_json["overrides"].is_array() &&
      !run_json["overrides"].empty()) {
    std::string o;
    for (const auto& v : run_json["overrides"])
      o += "<code>--set " + esc(scalar_text(v)) + "</code> ";
    s += "<tr><th>overrides</th><td>" + o + "</td></tr>\n";
  }
  s += "</table>\n";
  return s;
}

std::string failures(const RunResults& run) {
  const json& run_json = run.run();
  std::string s;
  for (const auto& n : run_json["nodes"]) {
    const std::string st = n.value("state", "");
    if (st != "failed" && st != "skipped") continue;
    s += fmt::format(
        "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", st,
        esc(n.value("id", "")), esc(n.value("kind", "")), esc(st), esc(n.value("location", "")),
        esc(n.value("error", "")));
  }
  if (s.empty()) return {};
  return "<section id=\"failed\"><h2>Failed nodes</h2>\n<p>What the run produced before and "
         "beside the failure is shown below; outputs of the failed nodes and of the nodes that "
         "depend on them are missing.</p>\n<table class=\"nodes\"><tr><th>node</th><th>kind</th>"
         "<th>state</th><th>manifest</th><th>cause</th></tr>\n" +
         s + "</table></section>\n";
}

std::string decisions(const RunResults& run) {
  const json& run_json = run.run();
  std::string s = "<section id=\"decisions\"><h2>Planner decisions</h2>\n";
  const json d = run_json.value("decisions", json::object());
  if (!d.is_object() || d.empty()) {
    s += "<p>The planner made no automatic choice for this capture.</p>\n";
  } else {
    s += "<table class=\"kv\" "
         "id=\"decisions-table\"><tr><th>choice</th><th>value</th><th>reason</th></tr>\n";
    for (const auto& [k, v] : d.items()) {
      std::string value, reason;
      if (v.is_object() && (v.contains("value") || v.contains("reason"))) {
        value = v.contains("value") ? scalar_text(v["value"]) : "";
        reason = v.contains("reason") ? scalar_text(v["reason"]) : "";
      } else {
        value = is_scalar(v) ? scalar_text(v) : v.dump();
      }
      s += "<tr><td>" + esc(k) + "</td><td>" + esc(value) + "</td><td>" + esc(reason) +
           "</td></tr>\n";
    }
    s += "</table>\n";
  }
  return s + "</section>\n";
}

std::string timings(const RunResults& run) {
  const json& run_json = run.run();
  std::string s = "<section id=\"timings\"><h2>Timings and cache</h2>\n";
  struct Kind {
    int nodes = 0, ran = 0, cached = 0, failed = 0;
    double seconds = 0;
  };
  std::map<std::string, Kind> kinds;
  std::vector<std::pair<double, std::string>> by_time;
  std::string rows;
  for (const auto& n : run_json["nodes"]) {
    const std::string st = n.value("state", ""), kind = n.value("kind", "");
    const double sec = n.value("seconds", 0.0);
    Kind& k = kinds[kind];
    ++k.nodes;
    if (st == "ran") ++k.ran, k.seconds += sec;
    if (st == "cached") ++k.cached;
    if (st == "failed" || st == "skipped") ++k.failed;
    if (st == "ran") by_time.emplace_back(sec, n.value("id", ""));
    std::string why = n.value("reason", "");
    if (n.contains("detail")) why += ": " + n.value("detail", "");
    rows += fmt::format(
        "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td "
        "class=\"n\">{:.3f}</td></tr>\n",
        esc(st), esc(n.value("id", "")), esc(kind), esc(st), esc(why), sec);
  }
  s += "<table class=\"nodes\" id=\"stage-table\"><tr><th>stage kind</th><th>nodes</th><th>ran</th>"
       "<th>cached</th><th>failed/skipped</th><th>seconds (ran)</th></tr>\n";
  std::vector<double> secs;
  std::vector<std::string> names, colours;
  for (const auto& [name, k] : kinds) {
    s += fmt::format(
        "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>"
        "<td class=\"n\">{}</td><td class=\"n\">{:.3f}</td></tr>\n",
        esc(name), k.nodes, k.ran, k.cached, k.failed, k.seconds);
    secs.push_back(k.seconds);
    names.push_back(name);
    colours.push_back("#4477aa");
  }
  s += "</table>\n";
  s += bar_chart(secs, colours, names, "timing-chart", "seconds (nodes that ran)");
  s += fmt::format(
      "<p>cache hits: {} of {} nodes came from the cache (their seconds are those of the run "
      "that made them).</p>\n",
      run_json.value("cached", 0), run_json.value("total", 0));
  s += "<details open><summary>every node: state, why it ran, seconds</summary>\n"
       "<table class=\"nodes\" id=\"node-table\"><tr><th>node</th><th>kind</th><th>state</th>"
       "<th>why</th><th>seconds</th></tr>\n" +
       rows + "</table></details>\n";
  return s + "</section>\n";
}

std::string outputs_list(const RunResults& run) {
  std::string s = "<section id=\"outputs\"><h2>Published outputs</h2>\n<ul>\n";
  std::string gallery;
  int shown = 0;
  for (const auto& p : run.graph().publications()) {
    const std::string to = p.to.generic_string();
    const bool dir = !p.from.output.empty() && p.from.output.back() == '/';
    const auto obj = run.output(p.from.node, p.from.output);
    std::error_code ec;
    const bool exists = fs::exists(run.out_dir() / p.to, ec);
    s += fmt::format("<li>{} from <code>{}</code> ({}){}</li>\n", run.link(to, dir),
                     esc(p.from.node), esc(p.from.output),
                     obj ? ""
                         : (exists ? " <b>left from an earlier run</b>: " : " <b>missing</b>: ") +
                               esc(obj ? "" : run.why_missing(p.from.node, p.from.output)));
    // Images published outside the result sections (HDR merges, probes...) get a thumbnail.
    const std::string ext = p.to.extension().string();
    if (!dir && obj && (ext == ".exr" || ext == ".hdr" || ext == ".png") &&
        p.to.generic_string().rfind("cells/", 0) != 0 && shown < 16) {
      ++shown;
      gallery += "<figure class=\"thumb\">" + image_or_placeholder(*obj, to, 256, 256) +
                 "<figcaption>" + esc(to) + "</figcaption></figure>\n";
    }
  }
  s += "</ul>\n";
  if (!gallery.empty()) s += "<div class=\"thumbs\">" + gallery + "</div>\n";
  return s + "</section>\n";
}

}  // namespace relight::report
