#pragma once
/// Generic JSON rendering for the run report (metrics, stage decisions, params): scalars as
/// key/value tables, arrays of flat objects as tables with plots of their error columns.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace relight::report {

/// Whether `j` is a scalar (number, string, bool or null).
bool is_scalar(const nlohmann::json& j);

/// A scalar as the page writes it (numbers through num(), strings unquoted, else JSON).
std::string scalar_text(const nlohmann::json& j);

/// Whether `j` is a non-empty array of objects.
bool is_row_array(const nlohmann::json& j);

/// A table of an array of flat objects (columns = the union of scalar keys; at most 400 rows,
/// said so), after line plots of its relative_rmse and psnr_db columns against the frame,
/// light or angle_deg column. `what` names the series.
std::string rows_table(const nlohmann::json& rows, std::string_view id, std::string_view what);

/// A JSON document of metrics: its "summary" object first, its scalars as a key/value table,
/// arrays of rows as rows_table(), nested objects as sub-headings (to depth 3).
std::string render_metrics_json(const nlohmann::json& j, const std::string& id, int depth = 0);

/// A node's params in one line ("key: value, ..."; "defaults" when empty), cut at 300 chars.
std::string params_text(const nlohmann::json& params);

}  // namespace relight::report
