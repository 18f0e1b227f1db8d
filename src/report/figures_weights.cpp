// Figure 2 of a result section: the weights of every rotation.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "io/image_io.h"
#include "report/charts.h"
#include "report/display.h"
#include "report/figures.h"
#include "report/html.h"

namespace relight::report {
namespace {

constexpr double kBarLevel = 0.3;     // linear level of a weight bar's brightest channel
constexpr double kHeatDecades = 3.0;  // the heat strip's log colour scale

/// The weights [K rotations, N basis images, 3] with what every figure of them shares.
struct WeightTable {
  explicit WeightTable(const Basis& basis) : b(basis) {}
  const Basis& b;
  int K = 0, N = 0;
  std::vector<double> angles;      ///< rotation angles (degrees) when weights.json has K of them
  double lmax = 0, wmax = 0;       ///< largest luminance and largest |channel| over all rotations
  int negative = 0;                ///< how many weights are negative
  std::vector<std::string> names;  ///< "index label" of each basis image
  bool by_masks = false;           ///< one mask per basis image
  std::string unit_word;           ///< "condition" (masks) or "light"

  double w(int k, int i, int c) const {
    return static_cast<double>(b.weights->v[(static_cast<std::size_t>(k) * N + i) * 3 + c]);
  }
  double lum(int k, int i) const {
    return 0.2126 * w(k, i, 0) + 0.7152 * w(k, i, 1) + 0.0722 * w(k, i, 2);
  }
  std::string rot_name(int k) const {
    return angles.empty() ? fmt::format("rotation {} of {}", k + 1, K)
                          : fmt::format("rotation {} of {} ({}°)", k + 1, K, num(angles[k]));
  }
};

WeightTable weight_table(const RunResults& run, const Basis& b) {
  WeightTable t(b);
  t.K = static_cast<int>(b.weights->shape[0]);
  t.N = static_cast<int>(b.weights->shape[1]);
  const int K = t.K, N = t.N;
  // The rotation angles: the weights' "angles" beside them (what relight reads), when it fits.
  const auto angles = run.artifact(b.weights_out->node, "angles");
  if (auto jp = angles ? run.path(*angles) : std::nullopt) {
    std::string why;
    if (auto j = read_json(*jp, why);
        j && j->contains("angles_deg") && (*j)["angles_deg"].is_array())
      for (const auto& a : (*j)["angles_deg"])
        t.angles.push_back(a.is_number() ? a.get<double>() : NAN);
  }
  if (t.angles.size() != static_cast<std::size_t>(K)) t.angles.clear();
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < N; ++i) {
      t.lmax = std::max(t.lmax, t.lum(k, i));
      for (int c = 0; c < 3; ++c) {
        t.wmax = std::max(t.wmax, std::fabs(t.w(k, i, c)));
        if (t.w(k, i, c) < 0) ++t.negative;
      }
    }
  const auto& labels = b.labels;
  for (int i = 0; i < N; ++i)
    t.names.push_back(static_cast<std::size_t>(i) < labels.size() &&
                              labels.size() == static_cast<std::size_t>(N)
                          ? fmt::format("{} {}", i, labels[static_cast<std::size_t>(i)])
                          : fmt::format("{}", i));
  t.by_masks = b.masks_ok && b.n_masks == N;
  t.unit_word = t.by_masks ? "condition" : "light";
  return t;
}

/// The heat strip's axes: rotations (about 8 ticks, by angle) and basis images (names when
/// they fit), with the red box of the selected rotation.
std::string heat_axes(const WeightTable& t, int left, int top, int dw, int dh, int tw, int th) {
  const int K = t.K, N = t.N;
  const auto& labels = t.b.labels;
  std::string axes = fmt::format(
      "<svg class=\"axes\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\">\n"
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n",
      tw, th, tw, th, left - 0.5, top - 0.5, dw + 1, dh + 1);
  const int xstep = std::max(1, K / 8);
  for (int k = 0; k < K; k += xstep) {
    const double x = left + (k + 0.5) * dw / K;
    axes += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#444\"/>"
        "<text x=\"{0:.1f}\" y=\"{3}\" font-size=\"10\" text-anchor=\"middle\">{4}</text>\n",
        x, top + dh, top + dh + 4, top + dh + 15,
        t.angles.empty() ? std::to_string(k + 1) : num(t.angles[k]) + "°");
  }
  axes += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\n",
                      left + dw / 2, th - 6,
                      t.angles.empty() ? "rotation" : "rotation of the env map (degrees)");
  const double rh = static_cast<double>(dh) / N;
  const bool ynames = rh >= 11;
  const int ystep = ynames ? 1 : std::max(1, static_cast<int>(std::ceil(12.0 / rh)));
  for (int i = 0; i < N; i += ystep) {
    std::string text = ynames && labels.size() == static_cast<std::size_t>(N)
                           ? labels[static_cast<std::size_t>(i)]
                           : std::to_string(i);
    if (text.size() > 20) text = text.substr(0, 19) + "…";
    axes +=
        fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"end\">{}</text>\n",
                    left - 3, top + (i + 0.5) * rh + 3.5, ynames ? 10 : 9, esc(text));
  }
  axes += fmt::format(
      "<text x=\"10\" y=\"{0}\" font-size=\"11\" transform=\"rotate(-90 10 {0})\" "
      "text-anchor=\"middle\">{1}</text>\n",
      top + dh / 2, t.unit_word);
  axes += fmt::format(
      "<rect class=\"sel\" x=\"{:.2f}\" y=\"{}\" width=\"{:.2f}\" height=\"{}\" fill=\"none\" "
      "stroke=\"#ff3030\" stroke-width=\"2\"/>\n</svg>",
      static_cast<double>(left), top - 1, std::max(2.0, static_cast<double>(dw) / K), dh + 2);
  return axes;
}

/// Heat strip: rows = basis images, columns = rotations, log colour scale over 3 decades.
std::string heat_strip(const WeightTable& t, const std::string& sec) {
  const int K = t.K, N = t.N;
  const auto& labels = t.b.labels;
  Rgb8 heat(K, N);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k) {
      const double l = t.lum(k, i);
      std::array<std::uint8_t, 3> c = {0, 0, 0};  // zero or negative: black
      if (l > 0 && t.lmax > 0)
        c = viridis(1.0 + std::clamp(std::log10(l / t.lmax), -kHeatDecades, 0.0) / kHeatDecades);
      std::copy(c.begin(), c.end(), heat.px(k, i));
    }
  const int dw = std::clamp(K * std::max(1, 720 / K), 360, 720);
  const int dh = std::clamp(N * 14, 96, 420);
  std::size_t longest = 3;
  if (labels.size() == static_cast<std::size_t>(N) && N * 14 <= 420)
    for (const auto& l : labels) longest = std::max(longest, std::min<std::size_t>(l.size(), 20));
  const int left = 24 + static_cast<int>(longest) * 6, top = 8, right = 12, bottom = 40;
  const int tw = left + dw + right, th = top + dh + bottom;
  std::string s = fmt::format(
      "<figure class=\"heatfig\" id=\"{}-weights-heat\"><div class=\"heat\" data-left=\"{}\" "
      "data-top=\"{}\" data-w=\"{}\" data-h=\"{}\" style=\"width:{}px;height:{}px\">{}{}</div>\n",
      sec, left, top, dw, dh, tw, th,
      img_tag(png_data_uri(png_bytes(heat)), sec + " weights by rotation",
              fmt::format(" class=\"map\" style=\"left:{}px;top:{}px;width:{}px;height:{}px\"",
                          left, top, dw, dh)),
      heat_axes(t, left, top, dw, dh, tw, th));
  s += fmt::format(
      "<div class=\"colourbar\"><span>≤ {} </span><i style=\"background:{}\"></i><span> {} "
      "(the largest weight)</span></div>\n",
      num(t.lmax * std::pow(10.0, -kHeatDecades)), viridis_css_gradient(), num(t.lmax));
  s += fmt::format(
      "<figcaption>Weight (luminance) of each of the {} basis images at each of the {} "
      "rotations, on a log scale over {} decades below the largest; black: zero{}. The red "
      "box is the rotation shown below; click a column to choose it.</figcaption></figure>\n",
      N, K, kHeatDecades, t.negative > 0 ? " or negative" : "");
  return s;
}

/// The selected rotation's bar chart (static: the first rotation; the script redraws it),
/// after the rotation picker when there are several.
std::string weight_bars(const WeightTable& t, const std::string& sec) {
  const int K = t.K, N = t.N;
  std::vector<double> lum0(static_cast<std::size_t>(N));
  std::vector<std::string> colours;
  for (int i = 0; i < N; ++i) {
    lum0[i] = t.lum(0, i);
    const double m = std::max({t.w(0, i, 0), t.w(0, i, 1), t.w(0, i, 2), 1e-30});
    // The weight's chromaticity at a mid-grey level, so pale weights still show on white.
    colours.push_back(css_colour(kBarLevel * t.w(0, i, 0) / m, kBarLevel * t.w(0, i, 1) / m,
                                 kBarLevel * t.w(0, i, 2) / m));
  }
  std::string s;
  if (K > 1)
    s += fmt::format(
        "<div class=\"rotpick\" id=\"{}-rotation\"><label>rotation <input type=\"range\" "
        "class=\"rot\" min=\"0\" max=\"{}\" value=\"0\" step=\"1\"></label> <output "
        "class=\"rot-label\">{}</output> <span class=\"note\">(arrow keys step; the page "
        "address may end in #rotation=N to open at rotation N)</span></div>\n",
        sec, K - 1, esc(t.rot_name(0)));
  s += fmt::format(
      "<figure class=\"weightsfig\">{}<figcaption>Weight of each of the {} basis images "
      "(luminance; bar colour = the weight's RGB chromaticity; the axis is the largest weight of "
      "all {} rotation{}) for <span class=\"rot-label\">{}</span>, from node <code>{}</code> "
      "(thesis fig. 4.9)</figcaption></figure>\n",
      bar_chart(lum0, colours, t.names, sec + "-weights", "weight (luminance)", t.lmax,
                t.unit_word == "light" ? "light (basis image)" : "condition (basis image)"),
      N, K, K == 1 ? "" : "s", esc(t.rot_name(0)), esc(t.b.weights_out->node));
  return s;
}

/// The basis image of each working-resolution pixel (its mask, else its Voronoi cell; -1 for
/// none), or empty when neither is one per basis image.
std::vector<int> label_map_of(const WeightTable& t) {
  const Basis& b = t.b;
  bool by_cells = false;
  if (!t.by_masks && b.cells_ok) {
    by_cells = true;
    for (float c : b.cells->v)
      if (!(c >= 0 && c < t.N)) by_cells = false;
  }
  std::vector<int> label_map;
  if (!t.by_masks && !by_cells) return label_map;
  label_map.resize(static_cast<std::size_t>(b.W) * b.H);
  for (int y = 0; y < b.H; ++y)
    for (int x = 0; x < b.W; ++x)
      label_map[static_cast<std::size_t>(y) * b.W + x] =
          t.by_masks ? b.mask_of(x, y) : b.cell_at(x, y);
  return label_map;
}

/// The cells or masks coloured by their weight at the first rotation.
std::string weight_map(const WeightTable& t, const std::vector<int>& label_map,
                       const std::string& sec) {
  const Basis& b = t.b;
  const int OW = b.OW, OH = b.OH;
  Rgb8 fig(OW, OH);
  const double norm = t.lmax > 0 ? 1.0 / t.lmax : 1.0;
  for (int oy = 0; oy < OH; ++oy)
    for (int ox = 0; ox < OW; ++ox) {
      const int i = label_map[static_cast<std::size_t>(b.src_y(oy)) * b.W + b.src_x(ox)];
      if (i < 0) continue;
      for (int ch = 0; ch < 3; ++ch)
        fig.px(ox, oy)[ch] = static_cast<std::uint8_t>(std::lround(
            255 * io::srgb_from_linear(static_cast<float>(std::max(0.0, t.w(0, i, ch) * norm)))));
    }
  return fmt::format(
      "<figure class=\"weightmap\" id=\"{}-weightmap\">{}<figcaption>each {} filled with its "
      "weight (linear, divided by the largest weight of all rotations, sRGB) for <span "
      "class=\"rot-label\">{}</span>{}</figcaption></figure>\n",
      sec,
      img_tag(png_data_uri(png_bytes(fig)), sec + " weights map",
              fmt::format(" width=\"{}\" class=\"map\"", OW)),
      t.by_masks ? "condition's mask" : "light's Voronoi cell", esc(t.rot_name(0)),
      !t.by_masks && t.K > 1 ? "; the cells are drawn where they are at rotation 0 (seen from the "
                               "object, the lights stay and the environment turns)"
                             : "");
}

/// The data the page's script needs to show any rotation: every weight as a 16-bit log code
/// (weight_code), the angles, and the cell/mask of each pixel (at most 256 wide).
std::string viewer_data(const WeightTable& t, const std::vector<int>& label_map,
                        const std::string& sec) {
  const int K = t.K, N = t.N, W = t.b.W, H = t.b.H;
  const double code_scale = t.wmax > 0 ? t.wmax : 1.0;
  std::string codes;
  codes.reserve(static_cast<std::size_t>(K) * N * 6);
  for (float v : t.b.weights->v) {
    const std::uint16_t c = weight_code(v, code_scale);
    codes.push_back(static_cast<char>(c & 0xFF));
    codes.push_back(static_cast<char>(c >> 8));
  }
  std::string angle_text;
  for (std::size_t k = 0; k < t.angles.size(); ++k) {
    if (k > 0) angle_text += ',';
    angle_text += fmt::format("{}", t.angles[k]);
  }
  std::string names_text;
  for (std::size_t i = 0; i < t.names.size(); ++i) {
    if (i > 0) names_text += '|';
    names_text += t.names[i];
  }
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
  return fmt::format(
      "<div class=\"wviewer\" hidden data-sec=\"{}\" data-k=\"{}\" data-n=\"{}\" "
      "data-scale=\"{}\" data-lmax=\"{}\" data-angles=\"{}\" data-names=\"{}\" "
      "data-weights=\"{}\"{}></div>\n",
      sec, K, N, fmt::format("{}", code_scale), fmt::format("{}", t.lmax > 0 ? t.lmax : 1.0),
      angle_text, esc(names_text), base64(codes), labels_attr);
}

}  // namespace

std::string weights_figures(const RunResults& run, const Basis& b, const std::string& sec) {
  std::string s = "<h3>Weights</h3>\n";
  if (!b.weights || b.weights->shape.size() != 3 || b.weights->shape[2] != 3)
    return s + placeholder("weights",
                           b.weights_why.empty()
                               ? b.weights_out->file + " is not a [rotations, lights, 3] array"
                               : b.weights_why);
  const WeightTable t = weight_table(run, b);
  if (t.negative > 0)
    s += fmt::format(
        "<p class=\"note\">{} of the {} weights (rotations x basis images x RGB) are negative; "
        "the bars show them as 0.</p>\n",
        t.negative, static_cast<std::size_t>(t.K) * t.N * 3);
  if (t.K > 1) s += heat_strip(t, sec);
  s += weight_bars(t, sec);
  const std::vector<int> label_map = label_map_of(t);
  if (!label_map.empty()) s += weight_map(t, label_map, sec);
  if (t.K > 1) s += viewer_data(t, label_map, sec);
  return s;
}

}  // namespace relight::report
