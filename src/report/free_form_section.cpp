// The report's "Free-form lights" section: from the collect_directions node's highlights.json,
// how many pictures gave a light, the pictures skipped for an uncertain highlight (on_uncertain:
// skip) with the reason, the pictures merged because their lights share one direction, and
// where the camera's field of view came from (manifest, EXIF or the orthographic default).
#include <fmt/format.h>

#include "report/html.h"
#include "report/sections.h"

namespace relight::report {

using nlohmann::json;

std::string free_form_section(const RunResults& run) {
  std::string s;
  for (const auto& n : run.graph().nodes()) {
    if (n.kind != "collect_directions") continue;
    const auto a = run.artifact(n.id, "highlights");
    const auto p = a ? run.path(*a) : std::nullopt;
    s += "<section id=\"free-form-lights\"><h2>Free-form lights</h2>\n";
    std::string why;
    const auto j = p ? read_json(*p, why) : std::nullopt;
    if (!j) {
      s += "<p class=\"note\">" + esc(a ? run.why_missing(*a) : "no highlights table") + " " +
           esc(why) + "</p>\n</section>\n";
      continue;
    }
    const json sum = j->value("summary", json::object());
    s += fmt::format(
        "<p>{} pictures, {} used ({} detected, {} manual), {} skipped, {} merged groups; "
        "confidence mean {}, least {} ({}).</p>\n",
        sum.value("count", 0), sum.value("used", sum.value("count", 0)),
        sum.value("detected", 0), sum.value("manual", 0), sum.value("skipped", 0),
        sum.value("merged_groups", 0), num(sum.value("mean_confidence", 0.0)),
        num(sum.value("min_confidence", 0.0)), esc(sum.value("least_confident", "")));
    const json skipped = j->value("skipped", json::array());
    if (!skipped.empty()) {
      s += "<table class=\"kv\" id=\"free-form-skipped\"><tr><th>skipped condition</th>"
           "<th>picture</th><th>why</th></tr>\n";
      for (const auto& k : skipped)
        s += "<tr><td>" + esc(k.value("condition", "")) + "</td><td>" + esc(k.value("image", "")) +
             "</td><td>" + esc(k.value("reason", "")) + "</td></tr>\n";
      s += "</table>\n";
    }
    const json merged = j->value("merged", json::array());
    if (!merged.empty()) {
      s += "<table class=\"kv\" id=\"free-form-merged\"><tr><th>merged conditions (one light "
           "direction)</th></tr>\n";
      for (const auto& m : merged) {
        std::string ids;
        for (const auto& c : m.value("conditions", json::array()))
          ids += (ids.empty() ? "" : ", ") + c.get<std::string>();
        s += "<tr><td>" + esc(ids) + "</td></tr>\n";
      }
      s += "</table>\n";
    }
    for (const auto& c : j->value("camera", json::array())) {
      if (c.contains("warning"))
        s += "<p class=\"note\">" + esc(c.value("warning", "")) + "</p>\n";
      else
        s += fmt::format("<p>Field of view: {} for {} pictures.</p>\n", esc(c.value("fov", "")),
                         c.value("conditions", json::array()).size());
    }
    s += "</section>\n";
  }
  return s;
}

}  // namespace relight::report
