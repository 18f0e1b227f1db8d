// The report's "Lighting model" section: the `basis` stage's cross-validation (choice.json,
// stages/basis.cpp): every candidate's error or why it was skipped, the chosen one marked.
#include <fmt/format.h>

#include "report/html.h"
#include "report/sections.h"

namespace relight::report {

std::string basis_choice(const RunResults& run) {
  std::string s;
  for (const auto& n : run.graph().nodes()) {
    if (n.kind != "basis") continue;
    s += "<section id=\"lighting-model\"><h2>Lighting model</h2>\n";
    const auto p = run.output(n.id, "choice.json");
    std::string why;
    const auto j = p ? read_json(*p, why) : std::nullopt;
    if (!j || !j->contains("candidates") || !(*j)["candidates"].is_array()) {
      s += "<p class=\"note\">" + esc(p ? why : run.why_missing(n.id, "choice.json")) +
           "</p></section>\n";
      continue;
    }
    const std::string chosen = j->value("chosen", "");
    s += "<p id=\"basis-summary\">" + esc(j->value("summary", "")) + "</p>\n";
    s += fmt::format(
        "<p class=\"note\">{} over {} lights on {} sampled pixels (relative RMSE of "
        "each held-out light's image, mean over the lights).</p>\n",
        esc(j->value("method", "")), j->value("lights", 0), j->value("sample_pixels", 0));
    s += "<table id=\"basis-candidates\"><tr><th>model</th><th>error</th></tr>\n";
    for (const auto& c : (*j)["candidates"]) {
      const std::string name = c.value("name", "?");
      const std::string cell = c.contains("error") && c["error"].is_number()
                                   ? fmt::format("{:.4f}", c["error"].get<double>())
                                   : "skipped: " + esc(c.value("skipped", ""));
      s += fmt::format("<tr{}><td>{}</td><td>{}</td></tr>\n", name == chosen ? " class=\"ok\"" : "",
                       esc(name), cell);
    }
    s += "</table></section>\n";
  }
  return s;
}

}  // namespace relight::report
