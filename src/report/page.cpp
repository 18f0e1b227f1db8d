#include "report/page.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <set>
#include <system_error>

#include "base/error.h"
#include "base/files.h"
#include "report/html.h"
#include "report/page_assets.h"
#include "report/run_results.h"
#include "report/sections.h"

namespace relight::report {
namespace {

namespace fs = std::filesystem;

std::string page_body(const RunResults& run) {
  if (!run.loaded())
    return "<h1>relight-pipeline run</h1>\n" + placeholder("run.json", run.load_error());
  std::string body = header(run);
  body += failures(run);
  std::set<std::string> shown_metrics;
  int results = 0;
  const auto& nodes = run.graph().nodes();
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].kind == "frames") {
      body += result_section(run, i, shown_metrics);
      ++results;
    }
  if (results == 0)
    body += "<p class=\"note\">This pipeline made no relit frames for this capture.</p>\n";
  // Metrics not tied to one result (e.g. leave-one-light-out of the capture itself).
  std::string other;
  for (const auto& n : nodes)
    if (run.writes(n, "metrics") && !shown_metrics.count(n.id))
      other += metrics_block(run, slug(n.id), n.id);
  if (!other.empty())
    body += "<section id=\"capture-metrics\"><h2>Capture metrics</h2>\n" + other + "</section>\n";
  body += basis_choice(run);
  body += hdr_section(run);
  body += free_form_section(run);
  body += decisions(run);
  body += timings(run);
  body += outputs_list(run);
  return body;
}

std::string render_page(const RunResults& run) {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<title>relight-pipeline report</title>\n";
  html += kPageStyle;
  html += "</head><body>\n";
  html += "<p id=\"load-status\" class=\"note\">(images not checked yet)</p>\n";
  html += page_body(run);
  html += kWeightsViewerScript;
  html += kLoadCheckScript;
  html += "</body></html>\n";
  return html;
}

}  // namespace

std::string render_run_report(const ReportInputs& in) {
  if (in.graph == nullptr) fail("report: no stage graph given");
  return render_page(RunResults(*in.graph, in.out_dir, in.cache_dir));
}

fs::path write_run_report(const ReportInputs& in) {
  const fs::path p = in.out_dir / "report.html";
  write_file_atomic(p, render_run_report(in));
  return p;
}

std::string render_failure_report(const std::string& pipeline, const std::string& capture,
                                  const std::string& error) {
  std::string body = "<h1>relight-pipeline run: " + esc(fs::path(pipeline).stem().string()) +
                     "</h1>\n<p id=\"run-status\" class=\"status bad\" data-status=\"failed\">"
                     "FAILED before any node ran</p>\n<table class=\"kv\" id=\"run-summary\">\n"
                     "<tr><th>pipeline</th><td>" +
                     esc(pipeline) + "</td></tr>\n<tr><th>capture</th><td>" + esc(capture) +
                     "</td></tr>\n</table>\n<section id=\"failed\"><h2>Why the run stopped</h2>\n"
                     "<pre class=\"error\" id=\"early-error\">" +
                     esc(error) +
                     "</pre>\n<p>Nothing was run or published. Fix the problem and run again; this "
                     "page is replaced by the next run's report.</p></section>\n";
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
         "<title>relight-pipeline report (failed)</title>\n" +
         std::string(kPageStyle) + "</head><body>\n" + body + "</body></html>\n";
}

std::string report_early_failure(const fs::path& out_dir, const std::string& pipeline,
                                 const std::string& capture, const std::string& error) {
  if (out_dir.empty()) return {};
  const fs::path page = out_dir / "report.html";
  std::error_code ec;
  if (fs::exists(page, ec) || ec) {
    std::string note = fmt::format(
        "relight-pipeline: note: {} was not updated: it still shows the previous run (this run "
        "stopped before running anything)",
        page.string());
    std::fprintf(stderr, "%s\n", note.c_str());
    return note;
  }
  try {
    write_file_atomic(page, render_failure_report(pipeline, capture, error));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relight-pipeline: warning: report.html not written: %s\n", e.what());
  }
  return {};
}

void write_report_or_warn(const ReportInputs& in) {
  if (in.out_dir.empty()) return;
  try {
    write_run_report(in);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relight-pipeline: warning: report.html not written: %s\n", e.what());
  }
}

}  // namespace relight::report
