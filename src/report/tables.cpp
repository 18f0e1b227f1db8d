#include "report/tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "report/charts.h"
#include "report/html.h"

namespace relight::report {

using nlohmann::json;

namespace {
constexpr std::size_t kMaxTableRows = 400;  // longer tables are cut (said so)
}  // namespace

bool is_scalar(const json& j) { return j.is_primitive(); }

std::string scalar_text(const json& j) {
  if (j.is_number()) return num(j.get<double>());
  if (j.is_string()) return j.get<std::string>();
  return j.dump();
}

bool is_row_array(const json& j) {
  if (!j.is_array() || j.empty()) return false;
  for (const auto& r : j)
    if (!r.is_object()) return false;
  return true;
}

/// A table of an array of flat objects (columns = the union of scalar keys), with a plot of
/// the error columns against the frame/light/angle column.
std::string rows_table(const json& rows, std::string_view id, std::string_view what) {
  std::vector<std::string> cols;
  for (const auto& r : rows)
    for (const auto& [k, v] : r.items())
      if (is_scalar(v) && std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
  std::string s;
  // Plot first: relative RMSE and PSNR are what a reader looks for.
  std::vector<double> xs;
  std::string x_label = "index";
  for (const char* xk : {"frame", "light", "angle_deg"})
    if (std::find(cols.begin(), cols.end(), xk) != cols.end()) {
      x_label = xk;
      break;
    }
  if (x_label != "index")
    for (const auto& r : rows) xs.push_back(r.value(x_label, 0.0));
  for (const char* yk : {"relative_rmse", "psnr_db"}) {
    if (std::find(cols.begin(), cols.end(), yk) == cols.end()) continue;
    std::vector<double> ys;
    for (const auto& r : rows) {
      const json v = r.value(yk, json());
      ys.push_back(v.is_number() ? v.get<double>() : NAN);
    }
    s += line_plot({{std::string(what) + " " + yk, ys}}, xs, x_label, yk,
                   fmt::format("{}-plot-{}", id, yk));
  }
  const bool long_table = rows.size() > 30;
  if (long_table) s += fmt::format("<details><summary>{} rows</summary>\n", rows.size());
  s += fmt::format("<table class=\"metrics-table\" id=\"{}\"><tr>", id);
  for (const auto& c : cols) s += "<th>" + esc(c) + "</th>";
  s += "</tr>\n";
  std::size_t n = 0;
  for (const auto& r : rows) {
    if (++n > kMaxTableRows) break;
    s += "<tr>";
    for (const auto& c : cols)
      s += "<td>" + (r.contains(c) ? esc(scalar_text(r[c])) : std::string()) + "</td>";
    s += "</tr>\n";
  }
  s += "</table>\n";
  if (rows.size() > kMaxTableRows)
    s += fmt::format("<p class=\"note\">first {} of {} rows shown</p>\n", kMaxTableRows,
                     rows.size());
  if (long_table) s += "</details>\n";
  return s;
}

/// A JSON document of metrics: its scalars as a key/value table, arrays of rows as tables with
/// plots, nested objects as sub-headings (depth-limited).
std::string render_metrics_json(const json& j, const std::string& id, int depth) {
  std::string s;
  if (!j.is_object()) {
    if (is_row_array(j)) return rows_table(j, id, id);
    return "<pre>" + esc(j.dump(1).substr(0, 4000)) + "</pre>\n";
  }
  std::string scalars;
  for (const auto& [k, v] : j.items())
    if (is_scalar(v))
      scalars += "<tr><th>" + esc(k) + "</th><td>" + esc(scalar_text(v)) + "</td></tr>\n";
  // A "summary" object reads best as a table of its own, first.
  if (j.contains("summary") && j["summary"].is_object()) {
    s += fmt::format("<table class=\"metrics-table summary\" id=\"{}-summary\">\n", id);
    for (const auto& [k, v] : j["summary"].items())
      s += "<tr><th>" + esc(k) + "</th><td>" + esc(is_scalar(v) ? scalar_text(v) : v.dump()) +
           "</td></tr>\n";
    s += "</table>\n";
  }
  if (!scalars.empty()) s += "<table class=\"kv\">\n" + scalars + "</table>\n";
  for (const auto& [k, v] : j.items()) {
    if (k == "summary" && v.is_object()) continue;
    if (is_row_array(v)) {
      s += rows_table(v, id + "-" + k, k);
    } else if (v.is_object() && depth < 3) {
      s += fmt::format("<h5>{}</h5>\n", esc(k));
      s += render_metrics_json(v, id + "-" + k, depth + 1);
    }
  }
  return s;
}

std::string params_text(const json& params) {
  if (!params.is_object() || params.empty()) return "defaults";
  std::string s;
  for (const auto& [k, v] : params.items()) {
    if (!s.empty()) s += ", ";
    s += k + ": " + (v.is_primitive() ? scalar_text(v) : v.dump());
    if (s.size() > 300) return s.substr(0, 300) + "…";
  }
  return s;
}

}  // namespace relight::report
