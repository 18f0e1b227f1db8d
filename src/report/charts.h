#pragma once
/// The run report's inline SVG charts (inline SVG needs no namespace declaration inside HTML):
/// bar charts (per-light weights, per-stage seconds) and line plots (per-frame metrics).
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace relight::report {

/// Vertical bars, one per value, each with its own fill colour and tooltip ("label: value").
/// The axis goes up to `axis_max` when it is positive, else to the largest value; negative and
/// non-finite values are drawn as 0. Labels are written flat when few and short, slanted when
/// up to 40 fit that way, else as every few indices. The <svg> carries id `id` and the plot's
/// top, base and axis maximum as data attributes (the weights viewer redraws the bars).
std::string bar_chart(const std::vector<double>& values, const std::vector<std::string>& colours,
                      const std::vector<std::string>& labels, std::string_view id,
                      std::string_view y_label, double axis_max = 0, std::string_view x_label = {});

/// A line plot of one or more named series against their index, or against `xs` when it has
/// one value per point; non-finite points are left out. Points are marked when at most 120.
std::string line_plot(const std::vector<std::pair<std::string, std::vector<double>>>& series,
                      const std::vector<double>& xs, std::string_view x_label,
                      std::string_view y_label, std::string_view id);

}  // namespace relight::report
