#include "report/charts.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "report/html.h"

namespace relight::report {

std::string bar_chart(const std::vector<double>& values, const std::vector<std::string>& colours,
                      const std::vector<std::string>& labels, std::string_view id,
                      std::string_view y_label, double axis_max, std::string_view x_label) {
  // Axis labels: the names when few and short, slanted when up to 40 fit that way, else every
  // few indices (names in tooltips).
  const double plot_w = 760 - 56 - 8;
  const double slot = plot_w / static_cast<double>(std::max<std::size_t>(1, values.size()));
  std::size_t longest = 0;
  for (const auto& l : labels) longest = std::max(longest, l.size());
  const bool flat = values.size() <= 16 && labels.size() == values.size() && longest * 6.5 < slot;
  const bool slanted = !flat && labels.size() == values.size() && values.size() <= 40 && slot >= 11;
  const double label_h =
      slanted ? 8 + 4.0 * static_cast<double>(std::min<std::size_t>(longest, 22)) : 16;
  const double w = 760, top = 10, left = 56, bottom = 12 + label_h + (x_label.empty() ? 0 : 14),
               h = 192 + bottom;
  double vmax = axis_max > 0 && std::isfinite(axis_max) ? axis_max : 0;
  if (vmax <= 0)
    for (double v : values)
      if (std::isfinite(v)) vmax = std::max(vmax, v);
  if (vmax <= 0) vmax = 1;
  const double bw = (w - left - 8) / std::max<std::size_t>(1, values.size());
  std::string s = fmt::format(
      "<svg id=\"{}\" class=\"chart\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "role=\"img\" data-top=\"{}\" data-base=\"{}\" data-vmax=\"{}\">\n",
      id, w, h, w, h, top, h - bottom, vmax);
  s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#444\"/>\n", left,
                   h - bottom, w - 4, h - bottom);
  s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#444\"/>\n", left, top,
                   left, h - bottom);
  s += fmt::format(
      "<text class=\"vmax\" x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n"
      "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">0</text>\n",
      left - 4, top + 10, num(vmax), left - 4, h - bottom);
  if (!x_label.empty())
    s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\n",
                     (left + w) / 2, h - 4, esc(x_label));
  s += fmt::format(
      "<text x=\"12\" y=\"{}\" font-size=\"11\" transform=\"rotate(-90 12 {})\" "
      "text-anchor=\"middle\">{}</text>\n",
      (h - bottom + top) / 2, (h - bottom + top) / 2, esc(y_label));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = std::isfinite(values[i]) ? std::max(0.0, values[i]) : 0.0;
    const double bh = (h - bottom - top) * v / vmax;
    s += fmt::format(
        "<rect class=\"bar\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
        "fill=\"{}\" stroke=\"#333\" stroke-width=\"0.3\" data-value=\"{}\"><title>{}: "
        "{}</title></rect>\n",
        left + (static_cast<double>(i) + 0.5) * bw - std::clamp(bw * 0.4, 0.25, 30.0),
        h - bottom - bh, std::clamp(bw * 0.8, 0.5, 60.0), bh,
        i < colours.size() ? colours[i] : "#4477aa", values[i],
        esc(i < labels.size() ? labels[i] : ""), num(values[i]));
  }
  const std::size_t step = flat || slanted ? 1 : std::max<std::size_t>(1, values.size() / 16);
  for (std::size_t i = 0; i < values.size(); i += step) {
    const double x = left + (static_cast<double>(i) + 0.5) * bw, y = h - bottom + 14;
    if (slanted) {
      std::string t = labels[i];
      if (t.size() > 22) t = t.substr(0, 21) + "…";
      s += fmt::format(
          "<text x=\"{0:.1f}\" y=\"{1}\" font-size=\"10\" text-anchor=\"end\" "
          "transform=\"rotate(-40 {0:.1f} {1})\">{2}</text>\n",
          x + 3, y - 4, esc(t));
    } else {
      s += fmt::format(
          "<text x=\"{:.1f}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\">{}</text>\n", x, y,
          esc(flat ? labels[i] : std::to_string(i)));
    }
  }
  s += "</svg>\n";
  return s;
}

std::string line_plot(const std::vector<std::pair<std::string, std::vector<double>>>& series,
                      const std::vector<double>& xs, std::string_view x_label,
                      std::string_view y_label, std::string_view id) {
  static constexpr std::array<const char*, 6> kColours = {"#d62728", "#1f77b4", "#2ca02c",
                                                          "#ff7f0e", "#9467bd", "#8c564b"};
  const double w = 760, h = 220, left = 64, bottom = 34, top = 10, right = 12;
  double ymin = INFINITY, ymax = -INFINITY;
  std::size_t n = 0;
  for (const auto& [name, v] : series) {
    n = std::max(n, v.size());
    for (double y : v)
      if (std::isfinite(y)) {
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
  }
  if (!std::isfinite(ymin)) ymin = 0, ymax = 1;
  if (ymin > 0 && ymin < 0.5 * ymax) ymin = 0;
  if (ymax - ymin < 1e-12) ymax = ymin + (ymin == 0 ? 1 : std::fabs(ymin) * 0.1);
  double xmin = 0, xmax = n > 1 ? static_cast<double>(n - 1) : 1;
  if (xs.size() == n && n > 0) {
    xmin = *std::min_element(xs.begin(), xs.end());
    xmax = *std::max_element(xs.begin(), xs.end());
    if (xmax - xmin < 1e-12) xmax = xmin + 1;
  }
  auto X = [&](std::size_t i) {
    const double x = xs.size() == n ? xs[i] : static_cast<double>(i);
    return left + (w - left - right) * (x - xmin) / (xmax - xmin);
  };
  auto Y = [&](double y) { return h - bottom - (h - bottom - top) * (y - ymin) / (ymax - ymin); };
  std::string s = fmt::format(
      "<svg id=\"{}\" class=\"chart plot\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "role=\"img\">\n",
      id, w, h, w, h);
  s += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n", left,
      top, w - left - right, h - bottom - top);
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n"
      "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n",
      left - 4, top + 10, num(ymax), left - 4, h - bottom, num(ymin));
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"11\">{}</text><text x=\"{}\" y=\"{}\" "
      "font-size=\"11\" text-anchor=\"end\">{}</text>\n",
      left, h - bottom + 14, num(xmin), w - right, h - bottom + 14, num(xmax));
  s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\n",
                   (left + w - right) / 2, h - 4, esc(x_label));
  s += fmt::format(
      "<text x=\"12\" y=\"{}\" font-size=\"11\" transform=\"rotate(-90 12 {})\" "
      "text-anchor=\"middle\">{}</text>\n",
      (h - bottom + top) / 2, (h - bottom + top) / 2, esc(y_label));
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& [name, v] = series[k];
    const char* colour = kColours[k % kColours.size()];
    std::string pts;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (std::isfinite(v[i])) pts += fmt::format("{:.1f},{:.1f} ", X(i), Y(v[i]));
    s += fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" points=\"{}\"/>\n",
                     colour, pts);
    if (v.size() <= 120)
      for (std::size_t i = 0; i < v.size(); ++i)
        if (std::isfinite(v[i]))
          s += fmt::format(
              "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.5\" fill=\"{}\"><title>{} {}: {}</title>"
              "</circle>\n",
              X(i), Y(v[i]), colour, esc(name), i, num(v[i]));
    s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"{}\">{}</text>\n", left + 8,
                     top + 14 + 13 * static_cast<double>(k), colour, esc(name));
  }
  s += "</svg>\n";
  return s;
}

}  // namespace relight::report
