// The report's "HDR calibration, alignment and ghosts" section: the capture's one camera
// response (solver, why, every solver's held-out residual) and, per hdr_merge node, the
// response it used, the bracket shifts of its alignment, its ghosted pixel fraction and its
// clipped / dark pixel counts.
#include <fmt/format.h>

#include "report/html.h"
#include "report/sections.h"

namespace relight::report {

namespace {

using nlohmann::json;

std::optional<json> node_json(const RunResults& run, const core::Node& n, const char* output) {
  const auto a = run.artifact(n.id, output);
  if (!a) return std::nullopt;
  const auto p = run.path(*a);
  if (!p) return std::nullopt;
  std::string why;
  return read_json(*p, why);
}

std::string response_block(const RunResults& run, const core::Node& n) {
  const auto j = node_json(run, n, "response");
  if (!j) return "<p class=\"note\">Response node " + esc(n.id) + ": no result.</p>\n";
  std::string s = "<table class=\"kv\" id=\"hdr-response\"><tr><th>solver</th><th>held-out "
                  "residual (stops)</th></tr>\n";
  for (const auto& sc : j->value("scores", json::array())) {
    std::string name = sc.value("solver", "");
    if (sc.value("degree", 0) > 0) name += fmt::format(" (degree {})", sc.value("degree", 0));
    const bool used = sc.value("solver", "") == j->value("solver", "");
    s += "<tr><td>" + esc(name) + (used ? " <b>(used)</b>" : "") + "</td><td>" +
         num(sc.value("held_out_stops", 0.0)) + "</td></tr>\n";
  }
  s += "</table>\n<p>" + esc(j->value("reason", "")) + fmt::format(
      "; {} sets, edges left out: {}, motion left out: {}.</p>\n", j->value("sets", 0),
      j->value("rejected_edges", 0), j->value("rejected_motion", 0));
  return s;
}

std::string merge_row(const RunResults& run, const core::Node& n) {
  const auto j = node_json(run, n, "report");
  if (!j) return "<tr><td>" + esc(n.id) + "</td><td colspan=\"5\">no result</td></tr>\n";
  std::string shifts = "-";
  if (j->contains("alignment")) {
    shifts.clear();
    for (const auto& s : (*j)["alignment"].value("shifts", json::array()))
      shifts += fmt::format("{}({:+d}, {:+d})", shifts.empty() ? "" : " ", s.value("dx", 0),
                            s.value("dy", 0));
  }
  const std::string ghost =
      j->contains("deghost")
          ? fmt::format("{:.2f}%", 100.0 * (*j)["deghost"].value("ghosted_fraction", 0.0))
          : "-";
  const json f = j->value("flags", json::object());
  std::string resp = j->value("response", "");
  if (j->contains("calibration")) resp += " (" + (*j)["calibration"].value("solver", "") + ")";
  return "<tr><td>" + esc(n.id) + "</td><td>" + esc(resp) + "</td><td>" + esc(shifts) +
         "</td><td>" + esc(ghost) + "</td><td>" +
         fmt::format("{} / {}", f.value("saturated_everywhere", 0), f.value("dark_everywhere", 0)) +
         "</td></tr>\n";
}

}  // namespace

std::string hdr_section(const RunResults& run) {
  std::string resp, rows;
  for (const auto& n : run.graph().nodes()) {
    if (n.kind == "response") resp += response_block(run, n);
    if (n.kind == "hdr_merge") rows += merge_row(run, n);
  }
  if (rows.empty()) return {};
  std::string s = "<section id=\"hdr\"><h2>HDR calibration, alignment and ghosts</h2>\n";
  s += resp.empty() ? "<p>No response was calibrated: every merge uses the capture's camera "
                      "curve.</p>\n"
                    : resp;
  s += "<table class=\"kv\" id=\"hdr-merges\"><tr><th>merge</th><th>response</th><th>bracket "
       "shifts (dx, dy) px</th><th>ghosted pixels</th><th>clipped / dark everywhere</th></tr>\n" +
       rows + "</table>\n</section>\n";
  return s;
}

}  // namespace relight::report
