#include "cli/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "cli/report_encode.h"
#include "io/image_io.h"

namespace relight::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kMaxImageWidth = 1024;  // embedded images are scaled down to fit this box
constexpr int kMaxImageHeight = 1024;
constexpr std::uintmax_t kMaxRawPngBytes = 3u << 20;  // PNGs up to this size are embedded as is
constexpr std::uintmax_t kMaxVideoBytes = 8u << 20;   // larger videos are linked, not embedded
constexpr std::size_t kMaxTableRows = 400;            // longer tables are cut (said so)
constexpr int kMapDisplayWidth = 384;                 // small env maps are enlarged to about this
constexpr double kPi = std::numbers::pi;
constexpr double kBarLevel = 0.3;  // linear level of a weight bar's brightest channel

std::string esc(std::string_view s) { return html_escape(s); }

std::string num(double v) {
  if (!std::isfinite(v)) return "–";
  const double a = std::fabs(v);
  if (a != 0.0 && (a < 1e-3 || a >= 1e6)) return fmt::format("{:.3e}", v);
  return fmt::format("{:.4g}", v);
}

std::string placeholder(std::string_view what, std::string_view why) {
  return fmt::format("<div class=\"missing\" data-missing=\"{}\"><b>{}</b>: {}</div>\n", esc(what),
                     esc(what), esc(why));
}

std::string img_tag(const std::string& uri, std::string_view name, std::string_view extra = {}) {
  return fmt::format("<img data-name=\"{}\" alt=\"{}\" src=\"{}\"{}>", esc(name), esc(name), uri,
                     extra);
}

std::optional<json> read_json(const fs::path& p, std::string& why) {
  try {
    return json::parse(read_file_text(p));
  } catch (const std::exception& e) {
    why = fmt::format("{}: {}", p.filename().string(), e.what());
    return std::nullopt;
  }
}

/// An image file as a PNG data URI (the file's own bytes when it is a small PNG), or the reason
/// it cannot be shown.
struct Embedded {
  std::string uri;
  std::string error;
  int width = 0, height = 0;
};

Embedded embed_image_file(const fs::path& path, int max_w = kMaxImageWidth,
                          int max_h = kMaxImageHeight) {
  Embedded e;
  try {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      e.error = "file not found: " + path.filename().string();
      return e;
    }
    const io::ImageInfo info = io::read_image_info(path);
    const Image image = io::read_image(path);  // the full check: corrupt data throws
    e.width = image.width;
    e.height = image.height;
    if (info.format == "png" && image.width <= max_w && image.height <= max_h &&
        fs::file_size(path, ec) <= kMaxRawPngBytes) {
      const auto bytes = read_file_bytes(path);
      e.uri =
          png_data_uri(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      return e;
    }
    const bool linear = info.format == "exr" || info.format == "hdr" || info.format == "pfm";
    const Rgb8 shown =
        downscale(to_display(image, linear, linear ? auto_exposure(image) : 1.0), max_w, max_h);
    e.width = shown.width;
    e.height = shown.height;
    e.uri = png_data_uri(png_bytes(shown));
  } catch (const std::exception& ex) {
    e.uri.clear();
    e.error = ex.what();
  }
  return e;
}

std::string image_or_placeholder(const fs::path& path, std::string_view name,
                                 int max_w = kMaxImageWidth, int max_h = kMaxImageHeight) {
  const Embedded e = embed_image_file(path, max_w, max_h);
  if (e.uri.empty()) return placeholder(name, e.error);
  // Small pictures (working-resolution maps, thumbnails) are enlarged on the page, pixelated.
  const int k = e.width > 0 ? std::clamp(kMapDisplayWidth / e.width, 1, 8) : 1;
  if (k == 1) return img_tag(e.uri, name);
  return img_tag(e.uri, name, fmt::format(" width=\"{}\" class=\"map\"", e.width * k));
}

/// A small float array blob read fully (shape and values), or an error.
struct Array {
  std::vector<std::uint64_t> shape;
  std::vector<float> v;
};

std::optional<Array> read_array(const fs::path& p, std::string& why) {
  try {
    io::MappedArray a(p);
    Array out;
    out.shape = a.shape();
    out.v.resize(static_cast<std::size_t>(a.element_count()));
    if (a.dtype() == io::DType::f32) {
      std::copy_n(a.f32(), out.v.size(), out.v.begin());
    } else {
      io::floats_from_halves(a.f16(), out.v.data(), out.v.size());
    }
    return out;
  } catch (const std::exception& e) {
    why = e.what();
    return std::nullopt;
  }
}

// ----------------------------------------------------------------------------------------------
// SVG charts (inline SVG needs no namespace declaration inside HTML).

/// Vertical bars, one per value, each with its own fill colour and tooltip.
/// The axis goes up to `axis_max` when it is positive, else to the largest value.
std::string bar_chart(const std::vector<double>& values, const std::vector<std::string>& colours,
                      const std::vector<std::string>& labels, std::string_view id,
                      std::string_view y_label, double axis_max = 0,
                      std::string_view x_label = {}) {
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

/// A line plot of one or more series against their index (or given x values).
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

std::string css_colour(double r, double g, double b) {
  auto c = [](double v) {
    return static_cast<int>(
        std::lround(255.0 * io::srgb_from_linear(static_cast<float>(
                                std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0))));
  };
  return fmt::format("rgb({},{},{})", c(r), c(g), c(b));
}

/// Distinct colours for labels (hue wheel), as linear RGB.
std::array<double, 3> palette(std::size_t k) {
  const double h = std::fmod(static_cast<double>(k) * 0.61803398875, 1.0) * 6.0;
  const double x = 1.0 - std::fabs(std::fmod(h, 2.0) - 1.0);
  std::array<double, 3> c{};
  switch (static_cast<int>(h)) {
    case 0:
      c = {1, x, 0};
      break;
    case 1:
      c = {x, 1, 0};
      break;
    case 2:
      c = {0, 1, x};
      break;
    case 3:
      c = {0, x, 1};
      break;
    case 4:
      c = {x, 0, 1};
      break;
    default:
      c = {1, 0, x};
      break;
  }
  for (double& v : c) v = 0.15 + 0.85 * v * v;  // linear, bright enough over dark maps
  return c;
}

// ----------------------------------------------------------------------------------------------
// Generic JSON rendering (metrics, decisions).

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
std::string render_metrics_json(const json& j, const std::string& id, int depth = 0) {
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

std::string slug(std::string_view s) {
  std::string out;
  for (char c : s) out.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '-');
  return out;
}

// ----------------------------------------------------------------------------------------------

struct NodeRun {
  json j;                               // the node's run.json entry
  std::map<std::string, fs::path> out;  // output name -> object path (ran / cached nodes)
  std::string state;
};

class Report {
 public:
  explicit Report(const ReportInputs& in) : in_(in) {}
  std::string render();

 private:
  // Output `name` of node `id` when the run produced it (ran / cached and the object exists).
  std::optional<fs::path> output(const std::string& id, const std::string& name) const;
  // Why output `name` of node `id` is not available, in words.
  std::string why_missing(const std::string& id, const std::string& name) const;
  std::vector<std::size_t> ancestors(std::size_t index) const;  // BFS order, nearest first
  std::optional<std::string> nearest_with(const std::vector<std::size_t>& anc,
                                          const std::string& output) const;
  std::vector<std::string> basis_labels(const std::string& relight_id) const;
  std::optional<std::string> weights_node(const std::vector<std::size_t>& anc,
                                          const std::string& relight_id) const;
  // How the result was made: weights node and params, normalisation, exposure, display.
  std::string settings(const std::string& sec, const std::vector<std::size_t>& anc,
                       const std::string& relight_id, const std::string& frames_id) const;
  std::string published_path(const std::string& id, const std::string& output) const;
  // A relative link to a published file or folder, or plain text when it does not exist.
  std::string link(const std::string& rel, bool dir = false) const;

  std::string header();
  std::string failures();
  std::string result_section(std::size_t frames_index, std::set<std::string>& shown_metrics);
  std::string env_figures(const std::string& sec, const std::vector<std::size_t>& anc,
                          const std::string& relight_id);
  std::string frames_block(const std::string& sec, const std::string& frames_id);
  std::string metrics_block(const std::string& sec, const std::string& node_id);
  std::string decisions();
  std::string timings();
  std::string outputs_list();

  const ReportInputs& in_;
  json run_;
  std::map<std::string, NodeRun> nodes_;
  std::string run_error_;
};

std::optional<fs::path> Report::output(const std::string& id, const std::string& name) const {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return std::nullopt;
  auto o = it->second.out.find(name);
  if (o == it->second.out.end()) return std::nullopt;
  std::error_code ec;
  if (!fs::exists(o->second, ec)) return std::nullopt;
  return o->second;
}

std::string Report::why_missing(const std::string& id, const std::string& name) const {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return fmt::format("node '{}' is not in this run", id);
  const NodeRun& n = it->second;
  if (n.state == "failed")
    return fmt::format("node '{}' failed: {}", id, n.j.value("error", std::string("?")));
  if (n.state == "skipped")
    return fmt::format("node '{}' was skipped: {}", id, n.j.value("error", std::string("?")));
  if (n.state != "ran" && n.state != "cached")
    return fmt::format("node '{}' did not run ({})", id, n.state);
  auto o = n.out.find(name);
  if (o == n.out.end()) return fmt::format("node '{}' has no output '{}'", id, name);
  return fmt::format("output '{}' of node '{}' is gone from the cache ({})", name, id,
                     o->second.string());
}

std::vector<std::size_t> Report::ancestors(std::size_t index) const {
  std::vector<std::size_t> order;
  std::set<std::size_t> seen{index};
  std::deque<std::size_t> q{index};
  while (!q.empty()) {
    const std::size_t i = q.front();
    q.pop_front();
    for (std::size_t d : in_.graph->dependencies(i))
      if (seen.insert(d).second) {
        order.push_back(d);
        q.push_back(d);
      }
  }
  return order;
}

std::optional<std::string> Report::nearest_with(const std::vector<std::size_t>& anc,
                                                const std::string& output) const {
  for (std::size_t i : anc) {
    const core::Node& n = in_.graph->nodes()[i];
    if (std::find(n.outputs.begin(), n.outputs.end(), output) != n.outputs.end()) return n.id;
  }
  return std::nullopt;
}

std::optional<std::string> Report::weights_node(const std::vector<std::size_t>& anc,
                                                const std::string& relight_id) const {
  // The relight node's "weights" slot, else the nearest node writing weights.rla.
  if (const core::Node* r = in_.graph->find(relight_id))
    for (const auto& slot : r->inputs)
      if (slot.name == "weights" && !slot.refs.empty())
        if (const auto* o = std::get_if<core::NodeOutputRef>(&slot.refs[0])) return o->node;
  return nearest_with(anc, "weights.rla");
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

std::string Report::settings(const std::string& sec, const std::vector<std::size_t>& anc,
                             const std::string& relight_id, const std::string& frames_id) const {
  std::string rows;
  auto row = [&](std::string_view k, const std::string& v_html) {
    rows += "<tr><th>" + esc(k) + "</th><td>" + v_html + "</td></tr>\n";
  };
  const auto w_id = weights_node(anc, relight_id);
  if (w_id)
    if (const core::Node* w = in_.graph->find(*w_id))
      row("weights", fmt::format("node <code>{}</code> (stage {}): {}", esc(w->id), esc(w->kind),
                                 esc(params_text(w->params))));
  const core::Node* r = in_.graph->find(relight_id);
  if (r != nullptr) {
    const std::string norm = r->params.value("normalise", std::string("max_channel_sum"));
    const double stops = r->params.value("exposure_stops", 0.0);
    std::string factors;
    if (auto p = output(relight_id, "relit/")) {
      std::string why;
      if (auto j = read_json(*p / "frames.json", why); j && j->contains("scale")) {
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& v : (*j)["scale"])
          if (v.is_number()) lo = std::min(lo, v.get<double>()), hi = std::max(hi, v.get<double>());
        if (std::isfinite(lo))
          factors = lo == hi ? fmt::format("; every frame's weights x {}", num(lo))
                             : fmt::format("; per-frame factor {} … {}", num(lo), num(hi));
      }
    }
    row("normalisation",
        esc(norm == "none" ? "none: frames in the env map's radiance units (radiometric)"
            : norm == "max_channel_sum"
                ? "max_channel_sum: each frame's weights divided by their largest channel "
                  "sum (thesis eq. 4.10-4.13)"
                : norm) +
            esc(factors));
    row("exposure", esc(stops == 0 ? std::string("0 f-stops (no change)")
                                   : fmt::format("{:+g} f-stops (weights x {})", stops,
                                                 num(std::exp2(stops)))));
  }
  if (const core::Node* f = in_.graph->find(frames_id)) {
    const double ds = f->params.value("display_stops", 0.0);
    row("display",
        esc(fmt::format("PNG frames, contact sheet and video: linear x 2^{} ({:+g} f-stops), "
                        "clipped to [0, 1], sRGB; EXR frames keep the linear values",
                        num(ds), ds)));
  }
  row("pictures on this page",
      "env maps tone-mapped so the 99th percentile of luminance is white (sRGB); small maps "
      "enlarged without smoothing");
  if (rows.empty()) return {};
  return fmt::format("<table class=\"kv\" id=\"{}-settings\">\n{}</table>\n", sec, rows);
}

std::string ref_label(const core::InputRef& r) {
  if (const auto* s = std::get_if<core::SourceRef>(&r)) return s->path.stem().string();
  const auto& o = std::get<core::NodeOutputRef>(r);
  // "office/sub/right_window_full/object" -> "right_window_full"; "hdr/c3" -> "c3";
  // "probe/dark_room" -> "dark_room"; a node of many outputs ("simulate") -> the output's stem.
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (at <= o.node.size()) {
    const auto slash = std::min(o.node.find('/', at), o.node.size());
    parts.push_back(o.node.substr(at, slash - at));
    at = slash + 1;
  }
  while (parts.size() > 1 && (parts.back() == "object" || parts.back() == "probe"))
    parts.pop_back();
  if (parts.size() == 1) return fs::path(o.output).stem().string();
  return parts.back();
}

/// Names of the basis images (the stack's inputs, in order) behind relight node `relight_id`.
std::vector<std::string> Report::basis_labels(const std::string& relight_id) const {
  std::vector<std::string> labels;
  const core::Node* r = in_.graph->find(relight_id);
  if (r == nullptr) return labels;
  for (const auto& slot : r->inputs) {
    if (slot.name != "stack" || slot.refs.empty()) continue;
    const auto* o = std::get_if<core::NodeOutputRef>(&slot.refs[0]);
    if (o == nullptr) continue;
    const core::Node* st = in_.graph->find(o->node);
    if (st == nullptr || st->inputs.empty()) continue;
    for (const auto& ref : st->inputs[0].refs) labels.push_back(ref_label(ref));
  }
  return labels;
}

std::string Report::published_path(const std::string& id, const std::string& output) const {
  for (const auto& p : in_.graph->publications())
    if (p.from.node == id && p.from.output == output) return p.to.generic_string();
  return {};
}

std::string Report::link(const std::string& rel, bool dir) const {
  std::error_code ec;
  const std::string shown = esc(rel) + (dir ? "/" : "");
  if (rel.empty() || !fs::exists(in_.out_dir / rel, ec)) return "<code>" + shown + "</code>";
  return "<a href=\"" + shown + "\">" + shown + "</a>";
}

std::string Report::header() {
  std::string s;
  const std::string pipeline = run_.value("pipeline", std::string("?"));
  const std::string capture = run_.value("capture", std::string("?"));
  const int total = run_.value("total", 0), ran = run_.value("ran", 0),
            cached = run_.value("cached", 0), failed = run_.value("failed", 0),
            skipped = run_.value("skipped", 0);
  const double seconds = run_.value("seconds", 0.0);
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
  if (run_.contains("overrides") && run_["overrides"].is_array() && !run_["overrides"].empty()) {
    std::string o;
    for (const auto& v : run_["overrides"]) o += "<code>--set " + esc(scalar_text(v)) + "</code> ";
    s += "<tr><th>overrides</th><td>" + o + "</td></tr>\n";
  }
  s += "</table>\n";
  return s;
}

std::string Report::failures() {
  std::string s;
  for (const auto& n : run_["nodes"]) {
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

std::string Report::env_figures(const std::string& sec, const std::vector<std::size_t>& anc,
                                const std::string& relight_id) {
  std::string s;
  const auto env_node = nearest_with(anc, "envmap.exr");
  const auto cells_node = nearest_with(anc, "cells.rla");
  const auto masks_node = nearest_with(anc, "masks.rla");
  const auto dir_node = nearest_with(anc, "directions.json");

  const std::optional<std::string> w_node = weights_node(anc, relight_id);

  // --- load what exists -----------------------------------------------------------------
  std::optional<Image> env;
  std::string env_why;
  if (env_node) {
    if (auto p = output(*env_node, "envmap.exr")) {
      try {
        env = io::read_image(*p);
        if (env->channels < 1 || env->width < 1) {
          env.reset();
          env_why = "empty env map";
        }
      } catch (const std::exception& e) {
        env_why = e.what();
      }
    } else {
      env_why = why_missing(*env_node, "envmap.exr");
    }
  } else {
    env_why = "no node of this result writes an envmap.exr";
  }
  std::optional<Array> cells, masks, weights;
  std::string cells_why, masks_why, weights_why;
  if (cells_node) {
    if (auto p = output(*cells_node, "cells.rla"))
      cells = read_array(*p, cells_why);
    else
      cells_why = why_missing(*cells_node, "cells.rla");
  }
  if (masks_node) {
    if (auto p = output(*masks_node, "masks.rla"))
      masks = read_array(*p, masks_why);
    else
      masks_why = why_missing(*masks_node, "masks.rla");
  }
  if (w_node) {
    if (auto p = output(*w_node, "weights.rla"))
      weights = read_array(*p, weights_why);
    else
      weights_why = why_missing(*w_node, "weights.rla");
  } else {
    weights_why = "no weights upstream of this result";
  }
  std::vector<std::array<double, 3>> dirs;
  std::vector<int> dir_group;
  std::string dir_why;
  if (dir_node) {
    if (auto p = output(*dir_node, "directions.json")) {
      if (auto j = read_json(*p, dir_why)) {
        try {
          for (const auto& d : j->at("directions"))
            dirs.push_back({d.at(0).get<double>(), d.at(1).get<double>(), d.at(2).get<double>()});
        } catch (const std::exception& e) {
          dir_why = std::string("directions.json: ") + e.what();
          dirs.clear();
        }
      }
      if (auto lp = output(*dir_node, "lights.json")) {
        std::string why;
        if (auto lj = read_json(*lp, why); lj && lj->contains("condition"))
          for (const auto& c : (*lj)["condition"])
            dir_group.push_back(c.is_number() ? c.get<int>() : 0);
      }
    } else {
      dir_why = why_missing(*dir_node, "directions.json");
    }
  }
  // Names of the basis images: a masks node's per-condition inputs (probes, masks) when they
  // are one per mask, else the stack's inputs.
  std::vector<std::string> labels = basis_labels(relight_id);
  if (masks_node && masks && masks->shape.size() == 3)
    if (const core::Node* mn = in_.graph->find(*masks_node)) {
      const std::size_t nm = masks->shape[0];
      const core::InputSlot* best = nullptr;
      for (const auto& slot : mn->inputs)
        if (slot.refs.size() == nm && (best == nullptr || slot.name == "probes")) best = &slot;
      if (best != nullptr) {
        labels.clear();
        for (const auto& ref : best->refs) labels.push_back(ref_label(ref));
      }
    }
  // Light directions are drawn only when they are those of this basis (one per basis image).
  if (weights && weights->shape.size() == 3 && !dirs.empty() && dirs.size() != weights->shape[1]) {
    dir_why.clear();
    dirs.clear();
    dir_group.clear();
  }
  const int W = env ? env->width : 0, H = env ? env->height : 0;
  auto shape_is = [](const std::optional<Array>& a, std::size_t dims) {
    return a && a->shape.size() == dims;
  };
  const bool cells_ok = env && shape_is(cells, 2) &&
                        cells->shape[0] == static_cast<std::uint64_t>(H) &&
                        cells->shape[1] == static_cast<std::uint64_t>(W);
  if (cells && !cells_ok && cells_why.empty())
    cells_why = "cells.rla does not match the env map's size";
  const bool masks_ok = env && shape_is(masks, 3) &&
                        masks->shape[1] == static_cast<std::uint64_t>(H) &&
                        masks->shape[2] == static_cast<std::uint64_t>(W);
  if (masks && !masks_ok && masks_why.empty())
    masks_why = "masks.rla does not match the env map's size";
  const int n_masks = masks_ok ? static_cast<int>(masks->shape[0]) : 0;

  auto cell_at = [&](int x, int y) {
    return static_cast<int>(cells->v[static_cast<std::size_t>(y) * W + x]);
  };
  auto mask_of = [&](int x, int y) {  // first mask holding the pixel, -1 when none
    for (int k = 0; k < n_masks; ++k)
      if (masks->v[(static_cast<std::size_t>(k) * H + y) * W + x] > 0.5f) return k;
    return -1;
  };
  auto in_mask = [&](int k, int x, int y) {
    return masks->v[(static_cast<std::size_t>(k) * H + y) * W + x] > 0.5f;
  };

  // Output grid: small maps are enlarged by an integer factor so borders are thin lines.
  const int scale = W > 0 ? std::clamp(kMapDisplayWidth / W, 1, 8) : 1;
  const int step = W > kMaxImageWidth ? (W + kMaxImageWidth - 1) / kMaxImageWidth : 1;
  const int OW = W > 0 ? W * scale / step : 0, OH = H > 0 ? H * scale / step : 0;
  auto src_x = [&](int ox) { return std::min(W - 1, ox * step / scale); };
  auto src_y = [&](int oy) { return std::min(H - 1, oy * step / scale); };

  // --- figure 1: env map with cells / masks and directions --------------------------------
  s += "<h3>Env map, lighting basis and light directions</h3>\n";
  if (!env) {
    s += placeholder("env map", env_why);
  } else {
    const Rgb8 base = to_display(*env, true, auto_exposure(*env));
    Rgb8 fig;
    fig.width = OW;
    fig.height = OH;
    fig.rgb.resize(static_cast<std::size_t>(OW) * OH * 3);
    for (int oy = 0; oy < OH; ++oy)
      for (int ox = 0; ox < OW; ++ox) {
        const int x = src_x(ox), y = src_y(oy);
        std::array<double, 3> c = {base.px(x, y)[0] / 255.0, base.px(x, y)[1] / 255.0,
                                   base.px(x, y)[2] / 255.0};
        if (masks_ok) {
          const int k = mask_of(x, y);
          if (k >= 0) {
            const auto p = palette(static_cast<std::size_t>(k));
            for (int ch = 0; ch < 3; ++ch)
              c[ch] = 0.55 * c[ch] + 0.45 * io::srgb_from_linear(static_cast<float>(p[ch]));
          }
          // Boundaries of every mask in its colour.
          const int xr = src_x(std::min(OW - 1, ox + 1)), yd = src_y(std::min(OH - 1, oy + 1));
          for (int m = 0; m < n_masks; ++m)
            if (in_mask(m, x, y) != in_mask(m, xr, y) || in_mask(m, x, y) != in_mask(m, x, yd)) {
              const auto p = palette(static_cast<std::size_t>(m));
              for (int ch = 0; ch < 3; ++ch)
                c[ch] = io::srgb_from_linear(static_cast<float>(p[ch]));
            }
        }
        if (cells_ok) {
          const int xr = src_x((ox + 1) % OW), yd = src_y(std::min(OH - 1, oy + 1));
          if (cell_at(x, y) != cell_at(xr, y) || cell_at(x, y) != cell_at(x, yd)) c = {1, 1, 1};
        }
        for (int ch = 0; ch < 3; ++ch)
          fig.px(ox, oy)[ch] =
              static_cast<std::uint8_t>(std::lround(std::clamp(c[ch], 0.0, 1.0) * 255));
      }
    std::string dots;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const auto& d = dirs[i];
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (!(len > 0)) continue;
      const double theta = std::acos(std::clamp(d[1] / len, -1.0, 1.0));
      const double phi = std::atan2(d[0], d[2]);
      const double u = (phi + kPi) / (2 * kPi) * 360.0, v = theta / kPi * 180.0;
      std::string fill = "#ff2020";
      if (i < dir_group.size()) {
        const auto p = palette(static_cast<std::size_t>(std::max(0, dir_group[i])));
        fill = css_colour(p[0], p[1], p[2]);
      }
      dots += fmt::format(
          "<circle class=\"light\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2.6\" fill=\"{}\" "
          "stroke=\"#000\" stroke-width=\"0.8\"><title>light {}{}: theta {:.1f}°, phi "
          "{:.1f}°</title></circle>\n",
          u, v, fill, i, i < labels.size() && dir_group.empty() ? " (" + esc(labels[i]) + ")" : "",
          theta * 180 / kPi, phi * 180 / kPi);
    }
    const std::string what = masks_ok && cells_ok ? "cells and masks"
                             : masks_ok           ? "light masks"
                             : cells_ok           ? "Voronoi cells"
                                                  : "env map";
    s += fmt::format("<figure class=\"envfig\" id=\"{}-basis\"><div class=\"overlay\">{}", sec,
                     img_tag(png_data_uri(png_bytes(fig)), sec + " env map with " + what,
                             fmt::format(" width=\"{}\" class=\"map\"", std::max(OW, 1))));
    s += fmt::format(
        "<svg class=\"dirs\" id=\"{}-directions\" viewBox=\"0 0 360 180\" "
        "preserveAspectRatio=\"none\">\n{}</svg></div>\n",
        sec, dots);
    std::string cap = fmt::format("{} ({}x{} working resolution, tone-mapped)", what, W, H);
    if (cells_ok) cap += "; white lines: Voronoi cell borders";
    if (!dirs.empty()) cap += fmt::format("; dots: the {} light directions", dirs.size());
    s += "<figcaption>" + esc(cap) + "</figcaption>";
    if (masks_ok) {
      s += "<div class=\"legend\">";
      for (int k = 0; k < n_masks; ++k) {
        const auto p = palette(static_cast<std::size_t>(k));
        const std::string name = static_cast<std::size_t>(k) < labels.size() &&
                                         labels.size() == static_cast<std::size_t>(n_masks)
                                     ? labels[static_cast<std::size_t>(k)]
                                     : fmt::format("mask {}", k);
        s += fmt::format("<span><i style=\"background:{}\"></i>{}</span> ",
                         css_colour(p[0], p[1], p[2]), esc(name));
      }
      s += "</div>";
    }
    s += "</figure>\n";
  }
  if (!cells_why.empty()) s += placeholder("Voronoi cells", cells_why);
  if (!masks_why.empty()) s += placeholder("light masks", masks_why);
  if (!dir_why.empty()) s += placeholder("light directions", dir_why);
  if (cells_node && output(*cells_node, "cells.png"))
    s += "<figure class=\"cellsfig\" id=\"" + sec + "-cells\">" +
         image_or_placeholder(*output(*cells_node, "cells.png"), sec + " cells.png") +
         "<figcaption>cells.png as the voronoi stage draws it (thesis figs. 4.7, 5.12)" +
         (published_path(*cells_node, "cells.png").empty()
              ? std::string()
              : ": " + link(published_path(*cells_node, "cells.png"))) +
         "</figcaption></figure>\n";
  else if (cells_node)
    s += placeholder("cells.png", why_missing(*cells_node, "cells.png"));

  // --- figure 2: weights, for every rotation ------------------------------------------------
  s += "<h3>Weights</h3>\n";
  if (!weights || weights->shape.size() != 3 || weights->shape[2] != 3) {
    s += placeholder("weights", weights_why.empty()
                                    ? "weights.rla is not a [rotations, lights, 3] array"
                                    : weights_why);
    return s;
  }
  const int K = static_cast<int>(weights->shape[0]), N = static_cast<int>(weights->shape[1]);
  auto w_at = [&](int k, int i, int c) {
    return static_cast<double>(weights->v[(static_cast<std::size_t>(k) * N + i) * 3 + c]);
  };
  auto lum_at = [&](int k, int i) {
    return 0.2126 * w_at(k, i, 0) + 0.7152 * w_at(k, i, 1) + 0.0722 * w_at(k, i, 2);
  };
  // The rotation angles: weights.json beside weights.rla (what relight reads), when it fits.
  std::vector<double> angles;
  if (auto jp = output(*w_node, "weights.json")) {
    std::string why;
    if (auto j = read_json(*jp, why);
        j && j->contains("angles_deg") && (*j)["angles_deg"].is_array())
      for (const auto& a : (*j)["angles_deg"])
        angles.push_back(a.is_number() ? a.get<double>() : NAN);
  }
  if (angles.size() != static_cast<std::size_t>(K)) angles.clear();
  auto rot_name = [&](int k) {
    return angles.empty() ? fmt::format("rotation {} of {}", k + 1, K)
                          : fmt::format("rotation {} of {} ({}°)", k + 1, K, num(angles[k]));
  };
  double lmax = 0, wmax = 0;  // largest luminance and largest |channel| over every rotation
  int negative = 0;
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < N; ++i) {
      lmax = std::max(lmax, lum_at(k, i));
      for (int c = 0; c < 3; ++c) {
        wmax = std::max(wmax, std::fabs(w_at(k, i, c)));
        if (w_at(k, i, c) < 0) ++negative;
      }
    }
  std::vector<std::string> names;
  for (int i = 0; i < N; ++i)
    names.push_back(static_cast<std::size_t>(i) < labels.size() &&
                            labels.size() == static_cast<std::size_t>(N)
                        ? fmt::format("{} {}", i, labels[static_cast<std::size_t>(i)])
                        : fmt::format("{}", i));
  const bool by_masks = masks_ok && n_masks == N;
  const std::string unit_word = by_masks ? "condition" : "light";
  if (negative > 0)
    s += fmt::format(
        "<p class=\"note\">{} of the {} weights (rotations x basis images x RGB) are negative; "
        "the bars show them as 0.</p>\n",
        negative, static_cast<std::size_t>(K) * N * 3);

  // Heat strip: rows = basis images, columns = rotations, log colour scale over 3 decades.
  if (K > 1) {
    constexpr double kDecades = 3.0;
    Rgb8 heat;
    heat.width = K;
    heat.height = N;
    heat.rgb.resize(static_cast<std::size_t>(K) * N * 3);
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < K; ++k) {
        const double l = lum_at(k, i);
        std::array<std::uint8_t, 3> c = {0, 0, 0};  // zero or negative: black
        if (l > 0 && lmax > 0)
          c = viridis(1.0 + std::clamp(std::log10(l / lmax), -kDecades, 0.0) / kDecades);
        std::copy(c.begin(), c.end(), heat.px(k, i));
      }
    const int dw = std::clamp(K * std::max(1, 720 / K), 360, 720);
    const int dh = std::clamp(N * 14, 96, 420);
    std::size_t longest = 3;
    if (labels.size() == static_cast<std::size_t>(N) && N * 14 <= 420)
      for (const auto& l : labels) longest = std::max(longest, std::min<std::size_t>(l.size(), 20));
    const int left = 24 + static_cast<int>(longest) * 6, top = 8, right = 12, bottom = 40;
    const int tw = left + dw + right, th = top + dh + bottom;
    std::string axes = fmt::format(
        "<svg class=\"axes\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\">\n"
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n",
        tw, th, tw, th, left - 0.5, top - 0.5, dw + 1, dh + 1);
    // x ticks: about 8 rotations, labelled with their angle.
    const int xstep = std::max(1, K / 8);
    for (int k = 0; k < K; k += xstep) {
      const double x = left + (k + 0.5) * dw / K;
      axes += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#444\"/>"
          "<text x=\"{0:.1f}\" y=\"{3}\" font-size=\"10\" text-anchor=\"middle\">{4}</text>\n",
          x, top + dh, top + dh + 4, top + dh + 15,
          angles.empty() ? std::to_string(k + 1) : num(angles[k]) + "°");
    }
    axes += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\n",
        left + dw / 2, th - 6, angles.empty() ? "rotation" : "rotation of the env map (degrees)");
    // y ticks: names when they fit, else every few indices.
    const double rh = static_cast<double>(dh) / N;
    const bool ynames = rh >= 11;
    const int ystep = ynames ? 1 : std::max(1, static_cast<int>(std::ceil(12.0 / rh)));
    for (int i = 0; i < N; i += ystep) {
      std::string t = ynames && labels.size() == static_cast<std::size_t>(N)
                          ? labels[static_cast<std::size_t>(i)]
                          : std::to_string(i);
      if (t.size() > 20) t = t.substr(0, 19) + "…";
      axes += fmt::format(
          "<text x=\"{}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"end\">{}</text>\n", left - 3,
          top + (i + 0.5) * rh + 3.5, ynames ? 10 : 9, esc(t));
    }
    axes += fmt::format(
        "<text x=\"10\" y=\"{0}\" font-size=\"11\" transform=\"rotate(-90 10 {0})\" "
        "text-anchor=\"middle\">{1}</text>\n",
        top + dh / 2, unit_word);
    axes += fmt::format(
        "<rect class=\"sel\" x=\"{:.2f}\" y=\"{}\" width=\"{:.2f}\" height=\"{}\" fill=\"none\" "
        "stroke=\"#ff3030\" stroke-width=\"2\"/>\n</svg>",
        static_cast<double>(left), top - 1, std::max(2.0, static_cast<double>(dw) / K), dh + 2);
    s += fmt::format(
        "<figure class=\"heatfig\" id=\"{}-weights-heat\"><div class=\"heat\" data-left=\"{}\" "
        "data-top=\"{}\" data-w=\"{}\" data-h=\"{}\" style=\"width:{}px;height:{}px\">{}{}</div>\n",
        sec, left, top, dw, dh, tw, th,
        img_tag(png_data_uri(png_bytes(heat)), sec + " weights by rotation",
                fmt::format(" class=\"map\" style=\"left:{}px;top:{}px;width:{}px;height:{}px\"",
                            left, top, dw, dh)),
        axes);
    s += fmt::format(
        "<div class=\"colourbar\"><span>≤ {} </span><i style=\"background:{}\"></i><span> {} "
        "(the largest weight)</span></div>\n",
        num(lmax * std::pow(10.0, -kDecades)), viridis_css_gradient(), num(lmax));
    s += fmt::format(
        "<figcaption>Weight (luminance) of each of the {} basis images at each of the {} "
        "rotations, on a log scale over {} decades below the largest; black: zero{}. The red "
        "box is the rotation shown below; click a column to choose it.</figcaption></figure>\n",
        N, K, kDecades, negative > 0 ? " or negative" : "");
  }

  // The selected rotation's bar chart (static: the first rotation; the script redraws it).
  std::vector<double> lum0(static_cast<std::size_t>(N));
  std::vector<std::string> colours;
  for (int i = 0; i < N; ++i) {
    lum0[i] = lum_at(0, i);
    const double m = std::max({w_at(0, i, 0), w_at(0, i, 1), w_at(0, i, 2), 1e-30});
    // The weight's chromaticity at a mid-grey level, so pale weights still show on white.
    colours.push_back(css_colour(kBarLevel * w_at(0, i, 0) / m, kBarLevel * w_at(0, i, 1) / m,
                                 kBarLevel * w_at(0, i, 2) / m));
  }
  if (K > 1)
    s += fmt::format(
        "<div class=\"rotpick\" id=\"{}-rotation\"><label>rotation <input type=\"range\" "
        "class=\"rot\" min=\"0\" max=\"{}\" value=\"0\" step=\"1\"></label> <output "
        "class=\"rot-label\">{}</output> <span class=\"note\">(arrow keys step; the page "
        "address may end in #rotation=N to open at rotation N)</span></div>\n",
        sec, K - 1, esc(rot_name(0)));
  s += fmt::format(
      "<figure class=\"weightsfig\">{}<figcaption>Weight of each of the {} basis images "
      "(luminance; bar colour = the weight's RGB chromaticity; the axis is the largest weight of "
      "all {} rotation{}) for <span class=\"rot-label\">{}</span>, from node <code>{}</code> "
      "(thesis fig. 4.9)</figcaption></figure>\n",
      bar_chart(lum0, colours, names, sec + "-weights", "weight (luminance)", lmax,
                unit_word == "light" ? "light (basis image)" : "condition (basis image)"),
      N, K, K == 1 ? "" : "s", esc(rot_name(0)), esc(*w_node));

  // Cells or masks coloured by their weight.
  bool by_cells = false;
  if (!by_masks && cells_ok) {
    by_cells = true;
    for (float c : cells->v)
      if (!(c >= 0 && c < N)) by_cells = false;
  }
  std::vector<int> label_map;  // basis image of each working-resolution pixel, -1 for none
  if (by_masks || by_cells) {
    label_map.resize(static_cast<std::size_t>(W) * H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        label_map[static_cast<std::size_t>(y) * W + x] = by_masks ? mask_of(x, y) : cell_at(x, y);
    Rgb8 fig;
    fig.width = OW;
    fig.height = OH;
    fig.rgb.assign(static_cast<std::size_t>(OW) * OH * 3, 0);
    const double norm = lmax > 0 ? 1.0 / lmax : 1.0;
    for (int oy = 0; oy < OH; ++oy)
      for (int ox = 0; ox < OW; ++ox) {
        const int i = label_map[static_cast<std::size_t>(src_y(oy)) * W + src_x(ox)];
        if (i < 0) continue;
        for (int ch = 0; ch < 3; ++ch)
          fig.px(ox, oy)[ch] = static_cast<std::uint8_t>(std::lround(
              255 *
              io::srgb_from_linear(static_cast<float>(std::max(0.0, w_at(0, i, ch) * norm)))));
      }
    s += fmt::format(
        "<figure class=\"weightmap\" id=\"{}-weightmap\">{}<figcaption>each {} filled with its "
        "weight (linear, divided by the largest weight of all rotations, sRGB) for <span "
        "class=\"rot-label\">{}</span>{}</figcaption></figure>\n",
        sec,
        img_tag(png_data_uri(png_bytes(fig)), sec + " weights map",
                fmt::format(" width=\"{}\" class=\"map\"", OW)),
        by_masks ? "condition's mask" : "light's Voronoi cell", esc(rot_name(0)),
        by_cells && K > 1 ? "; the cells are drawn where they are at rotation 0 (seen from the "
                            "object, the lights stay and the environment turns)"
                          : "");
  }

  // The data the page's script needs to show any rotation: every weight as a 16-bit log code
  // (weight_code), the angles, and the cell/mask of each pixel (at most 256 wide).
  if (K > 1) {
    const double code_scale = wmax > 0 ? wmax : 1.0;
    std::string codes;
    codes.reserve(static_cast<std::size_t>(K) * N * 6);
    for (float v : weights->v) {
      const std::uint16_t c = weight_code(v, code_scale);
      codes.push_back(static_cast<char>(c & 0xFF));
      codes.push_back(static_cast<char>(c >> 8));
    }
    std::string angle_text;
    for (std::size_t k = 0; k < angles.size(); ++k)
      angle_text += (k ? "," : "") + fmt::format("{}", angles[k]);
    std::string names_text;
    for (std::size_t i = 0; i < names.size(); ++i) names_text += (i ? "|" : "") + names[i];
    std::string labels_attr;
    if (!label_map.empty()) {
      const int lstep = std::max(1, (W + 255) / 256);
      const int LW = (W + lstep - 1) / lstep, LH = (H + lstep - 1) / lstep;
      std::string lb;
      lb.reserve(static_cast<std::size_t>(LW) * LH * 2);
      for (int y = 0; y < LH; ++y)
        for (int x = 0; x < LW; ++x) {
          const int l = label_map[static_cast<std::size_t>(std::min(H - 1, y * lstep)) * W +
                                  std::min(W - 1, x * lstep)];
          const auto c = static_cast<std::uint16_t>(l < 0 ? 0xFFFF : l);
          lb.push_back(static_cast<char>(c & 0xFF));
          lb.push_back(static_cast<char>(c >> 8));
        }
      labels_attr =
          fmt::format(" data-lw=\"{}\" data-lh=\"{}\" data-labels=\"{}\"", LW, LH, base64(lb));
    }
    s += fmt::format(
        "<div class=\"wviewer\" hidden data-sec=\"{}\" data-k=\"{}\" data-n=\"{}\" "
        "data-scale=\"{}\" data-lmax=\"{}\" data-angles=\"{}\" data-names=\"{}\" "
        "data-weights=\"{}\"{}></div>\n",
        sec, K, N, fmt::format("{}", code_scale), fmt::format("{}", lmax > 0 ? lmax : 1.0),
        angle_text, esc(names_text), base64(codes), labels_attr);
  }
  return s;
}

std::string Report::frames_block(const std::string& sec, const std::string& frames_id) {
  std::string s = "<h3>Frames</h3>\n";
  const auto dir = output(frames_id, "frames/");
  if (!dir) return s + placeholder("frames", why_missing(frames_id, "frames/"));
  const std::string pub = published_path(frames_id, "frames/");
  std::vector<fs::path> pngs, videos;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(*dir, ec)) {
    const std::string n = e.path().filename().string();
    const std::string ext = e.path().extension().string();
    if (ext == ".png" && n != "contact_sheet.png") pngs.push_back(e.path());
    if (ext == ".mp4" || ext == ".webm") videos.push_back(e.path());
  }
  std::sort(pngs.begin(), pngs.end());
  std::sort(videos.begin(), videos.end());
  std::string why;
  std::vector<double> angles;
  if (auto j = read_json(*dir / "frames.json", why); j && j->contains("angles_deg"))
    for (const auto& a : (*j)["angles_deg"])
      angles.push_back(a.is_number() ? a.get<double>() : NAN);
  s += fmt::format("<p>{} frame{}", std::max(angles.size(), pngs.size()),
                   std::max(angles.size(), pngs.size()) == 1 ? "" : "s");
  if (!angles.empty())
    s += fmt::format(", rotations {}° … {}°", num(angles.front()), num(angles.back()));
  if (!pub.empty()) s += ", published in " + link(pub, true);
  s += "</p>\n";
  const fs::path sheet = *dir / "contact_sheet.png";
  s += "<figure class=\"contact\" id=\"" + sec + "-contact-sheet\">";
  if (fs::exists(sheet, ec)) {
    s += image_or_placeholder(sheet, sec + " contact sheet");
  } else if (!pngs.empty()) {
    // No contact sheet was asked for: thumbnails of up to 24 frames, evenly spaced.
    const std::size_t n = std::min<std::size_t>(24, pngs.size());
    s += "<div class=\"thumbs\">";
    for (std::size_t k = 0; k < n; ++k)
      s += image_or_placeholder(pngs[k * pngs.size() / n],
                                sec + " frame " + pngs[k * pngs.size() / n].stem().string(), 192,
                                192);
    s += "</div>";
  } else {
    s += placeholder(sec + " contact sheet", "the frames stage wrote no PNG frames");
  }
  s += "<figcaption>contact sheet of the frames</figcaption></figure>\n";
  for (const auto& v : videos) {
    const std::string rel = pub.empty() ? std::string() : pub + "/" + v.filename().string();
    const std::uintmax_t size = fs::file_size(v, ec);
    const std::string type = v.extension() == ".webm" ? "video/webm" : "video/mp4";
    s += "<figure class=\"video\">";
    if (!ec && size > 0 && size <= kMaxVideoBytes) {
      try {
        const auto bytes = read_file_bytes(v);
        s += fmt::format(
            "<video controls loop muted playsinline width=\"384\" data-name=\"{}\" "
            "src=\"data:{};base64,{}\">"
            "</video>",
            esc(sec + " " + v.filename().string()), type,
            base64(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size())));
      } catch (const std::exception& e) {
        s += placeholder("video", e.what());
      }
    } else if (!rel.empty()) {
      s += fmt::format(
          "<video controls loop muted playsinline width=\"384\" data-name=\"{}\" src=\"{}\">"
          "</video>"
          "<p>The video is {:.1f} MB, too large to embed; it is linked: {}</p>",
          esc(sec + " " + v.filename().string()), esc(rel), static_cast<double>(size) / (1 << 20),
          link(rel));
    } else {
      s += placeholder("video", "too large to embed and not published");
    }
    s += "<figcaption>" + esc(rel.empty() ? v.filename().string() : rel) +
         "</figcaption></figure>\n";
  }
  if (videos.empty())
    s += "<p class=\"note\">No video (ffmpeg missing, video: no, or a single frame).</p>\n";
  return s;
}

std::string Report::metrics_block(const std::string& sec, const std::string& node_id) {
  std::string s = fmt::format("<h4>{}</h4>\n", esc(node_id));
  const auto p = output(node_id, "metrics.json");
  if (!p) return s + placeholder("metrics", why_missing(node_id, "metrics.json"));
  std::string why;
  const auto j = read_json(*p, why);
  if (!j) return s + placeholder("metrics", why);
  const std::string pub = published_path(node_id, "metrics.json");
  if (!pub.empty()) s += "<p>published as " + link(pub) + "</p>\n";
  s += "<div class=\"metrics\" id=\"" + sec + "-metrics\">\n" +
       render_metrics_json(*j, sec + "-metrics") + "</div>\n";
  return s;
}

std::string Report::result_section(std::size_t fi, std::set<std::string>& shown_metrics) {
  const core::Node& f = in_.graph->nodes()[fi];
  std::string name = f.id;
  if (name.rfind("frames/", 0) == 0) name = name.substr(7);
  const std::string sec = "result-" + slug(name);
  const auto anc = ancestors(fi);
  std::string relight_id;
  for (std::size_t i : anc)
    if (in_.graph->nodes()[i].kind == "relight") {
      relight_id = in_.graph->nodes()[i].id;
      break;
    }
  std::string s =
      fmt::format("<section class=\"result\" id=\"{}\"><h2>Result: {}</h2>\n", sec, esc(name));
  s += settings(sec, anc, relight_id, f.id);
  s += env_figures(sec, anc, relight_id);
  s += frames_block(sec, f.id);
  // Metrics computed downstream of this result's relight node (or of its frames).
  const std::string root = relight_id.empty() ? f.id : relight_id;
  const std::size_t root_index = in_.graph->index_of(root);
  std::string metrics;
  for (std::size_t i = 0; i < in_.graph->nodes().size(); ++i) {
    const core::Node& n = in_.graph->nodes()[i];
    if (std::find(n.outputs.begin(), n.outputs.end(), "metrics.json") == n.outputs.end()) continue;
    const auto a = ancestors(i);
    if (std::find(a.begin(), a.end(), root_index) == a.end()) continue;
    shown_metrics.insert(n.id);
    metrics += metrics_block(sec + "-" + slug(n.id), n.id);
  }
  if (!metrics.empty()) s += "<h3>Metrics</h3>\n" + metrics;
  // Published JSON of this result's upstream nodes (basis, optimisation): their auto choices.
  for (std::size_t i : anc) {
    const core::Node& n = in_.graph->nodes()[i];
    for (const auto& o : n.outputs) {
      if (o.size() < 5 || o.substr(o.size() - 5) != ".json" || published_path(n.id, o).empty() ||
          o == "metrics.json")
        continue;
      const auto p = output(n.id, o);
      if (!p) continue;
      std::string why;
      const auto j = read_json(*p, why);
      if (!j || !j->is_object() || !j->contains("auto")) continue;
      s += fmt::format("<h4>Stage decision: {} ({})</h4>\n", esc(n.id), esc(o));
      s += render_metrics_json((*j)["auto"], sec + "-auto-" + slug(n.id));
    }
  }
  return s + "</section>\n";
}

std::string Report::decisions() {
  std::string s = "<section id=\"decisions\"><h2>Planner decisions</h2>\n";
  const json d = run_.value("decisions", json::object());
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

std::string Report::timings() {
  std::string s = "<section id=\"timings\"><h2>Timings and cache</h2>\n";
  struct Kind {
    int nodes = 0, ran = 0, cached = 0, failed = 0;
    double seconds = 0;
  };
  std::map<std::string, Kind> kinds;
  std::vector<std::pair<double, std::string>> by_time;
  std::string rows;
  for (const auto& n : run_["nodes"]) {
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
      run_.value("cached", 0), run_.value("total", 0));
  s += "<details open><summary>every node: state, why it ran, seconds</summary>\n"
       "<table class=\"nodes\" id=\"node-table\"><tr><th>node</th><th>kind</th><th>state</th>"
       "<th>why</th><th>seconds</th></tr>\n" +
       rows + "</table></details>\n";
  return s + "</section>\n";
}

std::string Report::outputs_list() {
  std::string s = "<section id=\"outputs\"><h2>Published outputs</h2>\n<ul>\n";
  std::string gallery;
  int shown = 0;
  for (const auto& p : in_.graph->publications()) {
    const std::string to = p.to.generic_string();
    const bool dir = !p.from.output.empty() && p.from.output.back() == '/';
    const auto obj = output(p.from.node, p.from.output);
    std::error_code ec;
    const bool exists = fs::exists(in_.out_dir / p.to, ec);
    s += fmt::format("<li>{} from <code>{}</code> ({}){}</li>\n", link(to, dir), esc(p.from.node),
                     esc(p.from.output),
                     obj ? ""
                         : (exists ? " <b>left from an earlier run</b>: " : " <b>missing</b>: ") +
                               esc(obj ? "" : why_missing(p.from.node, p.from.output)));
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

constexpr const char* kStyle = R"(<style>
body{font-family:sans-serif;margin:1.5em;max-width:1200px;color:#222}
h1{font-size:1.5em}h2{border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;font-size:.85em;text-align:left}
td.n{text-align:right}tr.failed td,tr.skipped td{background:#fdd}
.status{font-weight:bold;padding:.3em .6em;display:inline-block}.status.ok{background:#dfd}.status.bad{background:#fbb}
.missing{border:2px dashed #c33;background:#fee;padding:.6em;margin:.4em 0;max-width:720px}
.overlay{position:relative;display:inline-block;line-height:0}.overlay svg.dirs{position:absolute;left:0;top:0;width:100%;height:100%}
img.map{image-rendering:pixelated}figure{margin:.6em 0}figcaption{font-size:.8em;color:#555}
.legend span{display:inline-block;margin-right:.8em;font-size:.8em}.legend i{display:inline-block;width:.9em;height:.9em;margin-right:.3em;vertical-align:middle}
.thumbs{display:flex;flex-wrap:wrap;gap:6px}.thumbs img{max-width:256px}
video{max-width:100%}.note{color:#666;font-size:.85em}
.heat{position:relative}.heat img{position:absolute;cursor:crosshair}.heat svg.axes{position:absolute;left:0;top:0;pointer-events:none}
.colourbar{font-size:.8em}.colourbar i{display:inline-block;width:240px;height:.9em;vertical-align:middle}
.rotpick{margin:.4em 0}.rotpick input{width:420px;vertical-align:middle}.rotpick output{font-weight:bold}
</style>
)";

// The weights viewer: shows any rotation's weights (bar chart, weight map, heat-strip marker)
// from the data of a .wviewer element (16-bit log codes, see weight_code in report_encode.h).
// The static page shows the first rotation; without scripts it stays so.
constexpr const char* kViewerScript = R"(<script>
(function(){
  function bytes(b64){var s=atob(b64||''),a=new Uint8Array(s.length);for(var i=0;i<s.length;i++)a[i]=s.charCodeAt(i);return a;}
  function srgb(x){x=Math.max(0,Math.min(1,x));return x<=0.0031308?12.92*x:1.055*Math.pow(x,1/2.4)-0.055;}
  function css(r,g,b){return 'rgb('+Math.round(255*srgb(r))+','+Math.round(255*srgb(g))+','+Math.round(255*srgb(b))+')';}
  function fmt(v){if(v===0)return '0';var a=Math.abs(v);return (a<1e-3||a>=1e6)?v.toExponential(3):String(+v.toPrecision(4));}
  var want=/rotation=(\d+)/.exec(location.hash||'');
  var views=document.querySelectorAll('.wviewer');
  for(var q=0;q<views.length;q++)(function(v){
    var K=+v.dataset.k,N=+v.dataset.n,scale=+v.dataset.scale,lmax=+v.dataset.lmax,sec=v.dataset.sec;
    var raw=bytes(v.dataset.weights),W=new Float64Array(K*N*3);
    for(var j=0;j<K*N*3;j++){var c=raw[2*j]|(raw[2*j+1]<<8);
      if(c){var m=c&32767,x=scale*Math.pow(10,(m-1)/32766*8-8);W[j]=(c&32768)?-x:x;}}
    var angles=v.dataset.angles?v.dataset.angles.split(',').map(Number):[];
    var names=(v.dataset.names||'').split('|');
    var chart=document.getElementById(sec+'-weights');
    var bars=chart?chart.querySelectorAll('rect.bar'):[];
    var top=chart?+chart.dataset.top:0,base=chart?+chart.dataset.base:0,vmax=chart?+chart.dataset.vmax:1;
    var range=document.querySelector('#'+sec+'-rotation input.rot');
    var labelsOut=document.querySelectorAll('#'+sec+' .rot-label');
    var heat=document.querySelector('#'+sec+'-weights-heat .heat');
    var sel=heat?heat.querySelector('rect.sel'):null;
    var mapImg=document.querySelector('#'+sec+'-weightmap img');
    var LW=+v.dataset.lw||0,LH=+v.dataset.lh||0,lab=null;
    if(LW&&LH){var lb=bytes(v.dataset.labels);lab=new Uint16Array(LW*LH);for(var p=0;p<LW*LH;p++)lab[p]=lb[2*p]|(lb[2*p+1]<<8);}
    function name(k){return 'rotation '+(k+1)+' of '+K+(angles.length===K?' ('+fmt(angles[k])+'\u00b0)':'');}
    function show(k){
      k=Math.max(0,Math.min(K-1,k|0));
      for(var i=0;i<bars.length&&i<N;i++){
        var r=W[(k*N+i)*3],g=W[(k*N+i)*3+1],b=W[(k*N+i)*3+2],l=0.2126*r+0.7152*g+0.0722*b;
        var h=(base-top)*Math.max(0,Math.min(l,vmax))/vmax,mx=Math.max(r,g,b,1e-30);
        bars[i].setAttribute('y',(base-h).toFixed(2));bars[i].setAttribute('height',h.toFixed(2));
        bars[i].setAttribute('fill',css(0.3*r/mx,0.3*g/mx,0.3*b/mx));bars[i].setAttribute('data-value',l);
        var t=bars[i].querySelector('title');if(t)t.textContent=(names[i]||i)+': '+fmt(l);
      }
      if(chart)chart.setAttribute('data-rotation',k);
      for(var o=0;o<labelsOut.length;o++)labelsOut[o].textContent=name(k);
      if(range)range.value=k;
      if(sel&&heat){var dw=+heat.dataset.w;sel.setAttribute('x',(+heat.dataset.left+k*dw/K).toFixed(2));}
      if(mapImg&&lab){
        var cv=document.createElement('canvas');cv.width=LW;cv.height=LH;
        var cx=cv.getContext('2d'),im=cx.createImageData(LW,LH);
        for(var p=0;p<LW*LH;p++){var L=lab[p],o4=4*p;im.data[o4+3]=255;if(L>=N)continue;
          for(var ch=0;ch<3;ch++)im.data[o4+ch]=Math.round(255*srgb(Math.max(0,W[(k*N+L)*3+ch]/lmax)));}
        cx.putImageData(im,0,0);mapImg.src=cv.toDataURL('image/png');mapImg.setAttribute('data-rotation',k);
      }
      v.setAttribute('data-shown',k);
    }
    if(range)range.addEventListener('input',function(){show(+range.value);});
    if(heat){var hi=heat.querySelector('img');hi.addEventListener('click',function(e){
      var rc=hi.getBoundingClientRect();show(Math.floor((e.clientX-rc.left)/rc.width*K));});
      hi.addEventListener('mousemove',function(e){var rc=hi.getBoundingClientRect();
        var k=Math.floor((e.clientX-rc.left)/rc.width*K),i=Math.floor((e.clientY-rc.top)/rc.height*N);
        if(k>=0&&k<K&&i>=0&&i<N){var j=(k*N+i)*3;hi.title=(names[i]||i)+', '+name(k)+': '+fmt(0.2126*W[j]+0.7152*W[j+1]+0.0722*W[j+2]);}});}
    show(want?+want[1]:0);
  })(views[q]);
})();
</script>
)";

// Marks every image and video as loaded or not, for people and for the headless-browser test.
constexpr const char* kScript = R"(<script>
(function(){
  function mark(){
    var imgs=document.getElementsByTagName('img'),ok=0,bad=[];
    for(var i=0;i<imgs.length;i++){var im=imgs[i],good=im.complete&&im.naturalWidth>0;
      im.setAttribute('data-loaded',good?'yes':'no');if(good)ok++;else bad.push(im.getAttribute('data-name'));}
    var vids=document.getElementsByTagName('video'),vok=0;
    for(var k=0;k<vids.length;k++){if(vids[k].readyState>=1){vids[k].setAttribute('data-loaded','yes');vok++;}}
    var s=document.getElementById('load-status');
    s.setAttribute('data-images',imgs.length);s.setAttribute('data-images-loaded',ok);
    s.setAttribute('data-videos',vids.length);s.setAttribute('data-videos-loaded',vok);
    s.textContent=ok+' of '+imgs.length+' images loaded'+(bad.length?' (not loaded: '+bad.join(', ')+')':'')+
      (vids.length?'; '+vok+' of '+vids.length+' videos ready':'');
  }
  var vids=document.getElementsByTagName('video');
  for(var k=0;k<vids.length;k++){vids[k].addEventListener('loadedmetadata',mark);vids[k].addEventListener('error',function(e){e.target.setAttribute('data-loaded','error');mark();});}
  window.addEventListener('load',mark);
})();
</script>
)";

std::string Report::render() {
  std::string body;
  const fs::path run_json = in_.out_dir / "run.json";
  std::string why;
  auto j = read_json(run_json, why);
  if (!j || !j->is_object() || !j->contains("nodes") || !(*j)["nodes"].is_array()) {
    body = "<h1>relight-pipeline run</h1>\n" +
           placeholder("run.json", why.empty() ? "run.json has no node list" : why);
  } else {
    run_ = std::move(*j);
    for (const auto& n : run_["nodes"]) {
      NodeRun r;
      r.j = n;
      r.state = n.value("state", "");
      if ((r.state == "ran" || r.state == "cached") && n.contains("outputs") &&
          n["outputs"].is_object())
        for (const auto& [name, obj] : n["outputs"].items())
          if (obj.is_string() && !obj.get<std::string>().empty())
            r.out[name] = in_.cache_dir / "objects" / obj.get<std::string>();
      nodes_[n.value("id", "")] = std::move(r);
    }
    body += header();
    body += failures();
    std::set<std::string> shown_metrics;
    int results = 0;
    for (std::size_t i = 0; i < in_.graph->nodes().size(); ++i)
      if (in_.graph->nodes()[i].kind == "frames") {
        body += result_section(i, shown_metrics);
        ++results;
      }
    if (results == 0)
      body += "<p class=\"note\">This pipeline made no relit frames for this capture.</p>\n";
    // Metrics not tied to one result (e.g. leave-one-light-out of the capture itself).
    std::string other;
    for (const auto& n : in_.graph->nodes())
      if (std::find(n.outputs.begin(), n.outputs.end(), "metrics.json") != n.outputs.end() &&
          !shown_metrics.count(n.id))
        other += metrics_block(slug(n.id), n.id);
    if (!other.empty())
      body += "<section id=\"capture-metrics\"><h2>Capture metrics</h2>\n" + other + "</section>\n";
    body += decisions();
    body += timings();
    body += outputs_list();
  }
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<title>relight-pipeline report</title>\n";
  html += kStyle;
  html += "</head><body>\n";
  html += "<p id=\"load-status\" class=\"note\">(images not checked yet)</p>\n";
  html += body;
  html += kViewerScript;
  html += kScript;
  html += "</body></html>\n";
  return html;
}

}  // namespace

std::string render_run_report(const ReportInputs& in) {
  if (in.graph == nullptr) fail("report: no stage graph given");
  Report r(in);
  return r.render();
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
         std::string(kStyle) + "</head><body>\n" + body + "</body></html>\n";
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

}  // namespace relight::cli
