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
std::string bar_chart(const std::vector<double>& values, const std::vector<std::string>& colours,
                      const std::vector<std::string>& labels, std::string_view id,
                      std::string_view y_label) {
  const double w = 760, h = 220, left = 56, bottom = 28, top = 10;
  double vmax = 0;
  for (double v : values)
    if (std::isfinite(v)) vmax = std::max(vmax, v);
  if (vmax <= 0) vmax = 1;
  const double bw = (w - left - 8) / std::max<std::size_t>(1, values.size());
  std::string s = fmt::format(
      "<svg id=\"{}\" class=\"chart\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "role=\"img\">\n",
      id, w, h, w, h);
  s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#444\"/>\n", left,
                   h - bottom, w - 4, h - bottom);
  s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#444\"/>\n", left, top,
                   left, h - bottom);
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n"
      "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">0</text>\n",
      left - 4, top + 10, num(vmax), left - 4, h - bottom);
  s += fmt::format(
      "<text x=\"12\" y=\"{}\" font-size=\"11\" transform=\"rotate(-90 12 {})\" "
      "text-anchor=\"middle\">{}</text>\n",
      (h - bottom + top) / 2, (h - bottom + top) / 2, esc(y_label));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = std::isfinite(values[i]) ? std::max(0.0, values[i]) : 0.0;
    const double bh = (h - bottom - top) * v / vmax;
    s += fmt::format(
        "<rect class=\"bar\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
        "fill=\"{}\" stroke=\"#333\" stroke-width=\"0.3\"><title>{}: {}</title></rect>\n",
        left + i * bw + bw * 0.1, h - bottom - bh, std::max(0.5, bw * 0.8), bh,
        i < colours.size() ? colours[i] : "#4477aa", esc(i < labels.size() ? labels[i] : ""),
        num(values[i]));
  }
  // Axis labels: the names when few and short, else every few indices (names in tooltips).
  bool names = values.size() <= 16;
  for (const auto& l : labels) names = names && l.size() * 6.5 < bw;
  const std::size_t step = names ? 1 : std::max<std::size_t>(1, values.size() / 16);
  for (std::size_t i = 0; i < values.size(); i += step)
    s += fmt::format(
        "<text x=\"{:.1f}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\">{}</text>\n",
        left + (i + 0.5) * bw, h - bottom + 14,
        esc(names && i < labels.size() ? labels[i] : std::to_string(i)));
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

std::string ref_label(const core::InputRef& r) {
  if (const auto* s = std::get_if<core::SourceRef>(&r)) return s->path.stem().string();
  const auto& o = std::get<core::NodeOutputRef>(r);
  // "sub/right_window_full/object" -> "right_window_full"; "hdr/c3" -> "c3".
  std::string id = o.node;
  const auto first = id.find('/');
  if (first != std::string::npos) id = id.substr(first + 1);
  const auto last = id.rfind('/');
  if (last != std::string::npos && id.substr(last + 1) == "object") id = id.substr(0, last);
  return id;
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

  // Weights behind the relight node: its "weights" and "angles" slots.
  std::optional<std::string> w_node;
  if (const core::Node* r = in_.graph->find(relight_id))
    for (const auto& slot : r->inputs)
      if (slot.name == "weights" && !slot.refs.empty())
        if (const auto* o = std::get_if<core::NodeOutputRef>(&slot.refs[0])) w_node = o->node;
  if (!w_node) w_node = nearest_with(anc, "weights.rla");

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
  const std::vector<std::string> labels = basis_labels(relight_id);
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

  // --- figure 2: weights ------------------------------------------------------------------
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
  std::vector<double> lum(static_cast<std::size_t>(N));
  std::vector<std::string> colours, names;
  double lmax = 0;
  for (int i = 0; i < N; ++i) {
    lum[i] = 0.2126 * w_at(0, i, 0) + 0.7152 * w_at(0, i, 1) + 0.0722 * w_at(0, i, 2);
    lmax = std::max(lmax, lum[i]);
  }
  for (int i = 0; i < N; ++i) {
    const double m = std::max({w_at(0, i, 0), w_at(0, i, 1), w_at(0, i, 2), 1e-30});
    colours.push_back(css_colour(w_at(0, i, 0) / m, w_at(0, i, 1) / m, w_at(0, i, 2) / m));
    names.push_back(static_cast<std::size_t>(i) < labels.size() &&
                            labels.size() == static_cast<std::size_t>(N)
                        ? fmt::format("{} {}", i, labels[static_cast<std::size_t>(i)])
                        : fmt::format("{}", i));
  }
  s += fmt::format(
      "<figure class=\"weightsfig\">{}<figcaption>Weight of each of the {} basis images "
      "(luminance; bar colour = the weight's RGB chromaticity) for the first of {} rotation{}, "
      "from node <code>{}</code> (thesis fig. 4.9)</figcaption></figure>\n",
      bar_chart(lum, colours, names, sec + "-weights", "weight (luminance)"), N, K,
      K == 1 ? "" : "s", esc(*w_node));
  // Cells or masks coloured by their weight.
  const bool by_masks = masks_ok && n_masks == N;
  bool by_cells = false;
  if (!by_masks && cells_ok) {
    by_cells = true;
    for (float c : cells->v)
      if (!(c >= 0 && c < N)) by_cells = false;
  }
  if (by_masks || by_cells) {
    Rgb8 fig;
    fig.width = OW;
    fig.height = OH;
    fig.rgb.assign(static_cast<std::size_t>(OW) * OH * 3, 0);
    const double norm = lmax > 0 ? 1.0 / lmax : 1.0;
    for (int oy = 0; oy < OH; ++oy)
      for (int ox = 0; ox < OW; ++ox) {
        const int x = src_x(ox), y = src_y(oy);
        const int i = by_masks ? mask_of(x, y) : cell_at(x, y);
        if (i < 0) continue;
        for (int ch = 0; ch < 3; ++ch)
          fig.px(ox, oy)[ch] = static_cast<std::uint8_t>(std::lround(
              255 *
              io::srgb_from_linear(static_cast<float>(std::max(0.0, w_at(0, i, ch) * norm)))));
      }
    s += fmt::format(
        "<figure class=\"weightmap\" id=\"{}-weightmap\">{}<figcaption>each {} filled with its "
        "weight (first rotation, normalised to the largest)</figcaption></figure>\n",
        sec,
        img_tag(png_data_uri(png_bytes(fig)), sec + " weights map",
                fmt::format(" width=\"{}\" class=\"map\"", OW)),
        by_masks ? "mask" : "Voronoi cell");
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
</style>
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

void write_report_or_warn(const ReportInputs& in) {
  if (in.out_dir.empty()) return;
  try {
    write_run_report(in);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relight-pipeline: warning: report.html not written: %s\n", e.what());
  }
}

}  // namespace relight::cli
