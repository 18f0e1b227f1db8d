// Figure 1 of a result section: the env map with the lighting basis drawn over it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <numbers>

#include "io/image_io.h"
#include "report/display.h"
#include "report/figures.h"
#include "report/html.h"

namespace relight::report {
namespace {

constexpr double kPi = std::numbers::pi;

void read_env(const RunResults& run, Basis& b) {
  if (!b.env_out) {
    b.env_why = "no node of this result writes an envmap.exr";
    return;
  }
  const auto p = run.path(*b.env_out);
  if (!p) {
    b.env_why = run.why_missing(*b.env_out);
    return;
  }
  try {
    b.env = io::read_image(*p);
    if (b.env->channels < 1 || b.env->width < 1) {
      b.env.reset();
      b.env_why = "empty env map";
    }
  } catch (const std::exception& e) {
    b.env_why = e.what();
  }
}

/// Array artifact `out` into `a`, else the reason into `why`.
void read_array_output(const RunResults& run, const std::optional<Artifact>& out,
                       std::optional<Array>& a, std::string& why) {
  if (!out) return;
  if (auto p = run.path(*out))
    a = read_array(*p, why);
  else
    why = run.why_missing(*out);
}

void read_directions(const RunResults& run, Basis& b) {
  if (!b.dirs_out) return;
  const auto p = run.path(*b.dirs_out);
  if (!p) {
    b.dir_why = run.why_missing(*b.dirs_out);
    return;
  }
  if (auto j = read_json(*p, b.dir_why)) {
    try {
      for (const auto& d : j->at("directions"))
        b.dirs.push_back({d.at(0).get<double>(), d.at(1).get<double>(), d.at(2).get<double>()});
    } catch (const std::exception& e) {
      b.dir_why = b.dirs_out->file + ": " + e.what();
      b.dirs.clear();
    }
  }
  // The condition of each light, when the directions' node also writes a light table.
  const auto lights = run.artifact(b.dirs_out->node, "lights");
  if (auto lp = lights ? run.path(*lights) : std::nullopt) {
    std::string why;
    if (auto lj = read_json(*lp, why); lj && lj->contains("condition"))
      for (const auto& c : (*lj)["condition"])
        b.dir_group.push_back(c.is_number() ? c.get<int>() : 0);
  }
}

/// Names of the basis images: a masks node's per-condition inputs (probes, masks) when they are
/// one per mask, else the stack's inputs.
std::vector<std::string> basis_image_names(const RunResults& run, const Basis& b,
                                           const std::string& relight_id) {
  std::vector<std::string> labels = run.basis_labels(relight_id);
  if (b.masks_out && b.masks && b.masks->shape.size() == 3)
    if (const core::Node* mn = run.graph().find(b.masks_out->node)) {
      const std::size_t nm = b.masks->shape[0];
      const core::InputSlot* best = nullptr;
      for (const auto& slot : mn->inputs)
        if (slot.refs.size() == nm && (best == nullptr || slot.name == "probes")) best = &slot;
      if (best != nullptr) {
        labels.clear();
        for (const auto& ref : best->refs) labels.push_back(ref_label(ref));
      }
    }
  return labels;
}

/// Checks the arrays against the env map's size and sets the figures' pixel grid.
void fit_to_env(Basis& b) {
  b.W = b.env ? b.env->width : 0;
  b.H = b.env ? b.env->height : 0;
  const auto W = static_cast<std::uint64_t>(b.W), H = static_cast<std::uint64_t>(b.H);
  b.cells_ok = b.env && b.cells && b.cells->shape.size() == 2 && b.cells->shape[0] == H &&
               b.cells->shape[1] == W;
  if (b.cells && !b.cells_ok && b.cells_why.empty())
    b.cells_why = b.cells_out->file + " does not match the env map's size";
  b.masks_ok = b.env && b.masks && b.masks->shape.size() == 3 && b.masks->shape[1] == H &&
               b.masks->shape[2] == W;
  if (b.masks && !b.masks_ok && b.masks_why.empty())
    b.masks_why = b.masks_out->file + " does not match the env map's size";
  b.n_masks = b.masks_ok ? static_cast<int>(b.masks->shape[0]) : 0;
  b.scale = b.W > 0 ? std::clamp(kMapDisplayWidth / b.W, 1, 8) : 1;
  b.step = b.W > kMaxImageWidth ? (b.W + kMaxImageWidth - 1) / kMaxImageWidth : 1;
  b.OW = b.W > 0 ? b.W * b.scale / b.step : 0;
  b.OH = b.H > 0 ? b.H * b.scale / b.step : 0;
}

/// The env map (tone-mapped) with the masks tinted and outlined in their colours and the cell
/// borders in white, on the figures' grid.
Rgb8 basis_picture(const Basis& b) {
  const Rgb8 base = to_display(*b.env, true, auto_exposure(*b.env));
  const int OW = b.OW, OH = b.OH;
  Rgb8 fig(OW, OH);
  for (int oy = 0; oy < OH; ++oy)
    for (int ox = 0; ox < OW; ++ox) {
      const int x = b.src_x(ox), y = b.src_y(oy);
      std::array<double, 3> c = {base.px(x, y)[0] / 255.0, base.px(x, y)[1] / 255.0,
                                 base.px(x, y)[2] / 255.0};
      if (b.masks_ok) {
        const int k = b.mask_of(x, y);
        if (k >= 0) {
          const auto p = palette(static_cast<std::size_t>(k));
          for (int ch = 0; ch < 3; ++ch)
            c[ch] = 0.55 * c[ch] + 0.45 * io::srgb_from_linear(static_cast<float>(p[ch]));
        }
        // Boundaries of every mask in its colour.
        const int xr = b.src_x(std::min(OW - 1, ox + 1)), yd = b.src_y(std::min(OH - 1, oy + 1));
        for (int m = 0; m < b.n_masks; ++m)
          if (b.in_mask(m, x, y) != b.in_mask(m, xr, y) ||
              b.in_mask(m, x, y) != b.in_mask(m, x, yd)) {
            const auto p = palette(static_cast<std::size_t>(m));
            for (int ch = 0; ch < 3; ++ch) c[ch] = io::srgb_from_linear(static_cast<float>(p[ch]));
          }
      }
      if (b.cells_ok) {
        const int xr = b.src_x((ox + 1) % OW), yd = b.src_y(std::min(OH - 1, oy + 1));
        if (b.cell_at(x, y) != b.cell_at(xr, y) || b.cell_at(x, y) != b.cell_at(x, yd))
          c = {1, 1, 1};
      }
      for (int ch = 0; ch < 3; ++ch)
        fig.px(ox, oy)[ch] =
            static_cast<std::uint8_t>(std::lround(std::clamp(c[ch], 0.0, 1.0) * 255));
    }
  return fig;
}

/// The light directions as SVG dots over a 360 x 180 lat-long box, coloured by condition.
std::string direction_dots(const Basis& b) {
  std::string dots;
  for (std::size_t i = 0; i < b.dirs.size(); ++i) {
    const auto& d = b.dirs[i];
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0)) continue;
    const double theta = std::acos(std::clamp(d[1] / len, -1.0, 1.0));
    const double phi = std::atan2(d[0], d[2]);
    const double u = (phi + kPi) / (2 * kPi) * 360.0, v = theta / kPi * 180.0;
    std::string fill = "#ff2020";
    if (i < b.dir_group.size()) {
      const auto p = palette(static_cast<std::size_t>(std::max(0, b.dir_group[i])));
      fill = css_colour(p[0], p[1], p[2]);
    }
    dots += fmt::format(
        "<circle class=\"light\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2.6\" fill=\"{}\" "
        "stroke=\"#000\" stroke-width=\"0.8\"><title>light {}{}: theta {:.1f}°, phi "
        "{:.1f}°</title></circle>\n",
        u, v, fill, i,
        i < b.labels.size() && b.dir_group.empty() ? " (" + esc(b.labels[i]) + ")" : "",
        theta * 180 / kPi, phi * 180 / kPi);
  }
  return dots;
}

std::string mask_legend(const Basis& b) {
  std::string s = "<div class=\"legend\">";
  for (int k = 0; k < b.n_masks; ++k) {
    const auto p = palette(static_cast<std::size_t>(k));
    const std::string name = static_cast<std::size_t>(k) < b.labels.size() &&
                                     b.labels.size() == static_cast<std::size_t>(b.n_masks)
                                 ? b.labels[static_cast<std::size_t>(k)]
                                 : fmt::format("mask {}", k);
    s += fmt::format("<span><i style=\"background:{}\"></i>{}</span> ",
                     css_colour(p[0], p[1], p[2]), esc(name));
  }
  return s + "</div>";
}

}  // namespace

int Basis::src_x(int ox) const { return std::min(W - 1, ox * step / scale); }
int Basis::src_y(int oy) const { return std::min(H - 1, oy * step / scale); }

int Basis::cell_at(int x, int y) const {
  return static_cast<int>(cells->v[static_cast<std::size_t>(y) * W + x]);
}

int Basis::mask_of(int x, int y) const {
  for (int k = 0; k < n_masks; ++k)
    if (in_mask(k, x, y)) return k;
  return -1;
}

bool Basis::in_mask(int k, int x, int y) const {
  return masks->v[(static_cast<std::size_t>(k) * H + y) * W + x] > 0.5f;
}

Basis read_basis(const RunResults& run, const std::vector<std::size_t>& anc,
                 const std::string& relight_id) {
  Basis b;
  b.env_out = run.nearest_with(anc, "envmap");
  b.cells_out = run.nearest_with(anc, "cells");
  b.masks_out = run.nearest_with(anc, "masks");
  b.dirs_out = run.nearest_with(anc, "directions");
  b.weights_out = run.weights_of(anc, relight_id);
  read_env(run, b);
  read_array_output(run, b.cells_out, b.cells, b.cells_why);
  read_array_output(run, b.masks_out, b.masks, b.masks_why);
  if (b.weights_out)
    read_array_output(run, b.weights_out, b.weights, b.weights_why);
  else
    b.weights_why = "no weights upstream of this result";
  read_directions(run, b);
  b.labels = basis_image_names(run, b, relight_id);
  // Light directions are drawn only when they are those of this basis (one per basis image).
  if (b.weights && b.weights->shape.size() == 3 && !b.dirs.empty() &&
      b.dirs.size() != b.weights->shape[1]) {
    b.dir_why.clear();
    b.dirs.clear();
    b.dir_group.clear();
  }
  fit_to_env(b);
  return b;
}

std::string basis_figure(const RunResults& run, const Basis& b, const std::string& sec) {
  std::string s = "<h3>Env map, lighting basis and light directions</h3>\n";
  if (!b.env) {
    s += placeholder("env map", b.env_why);
  } else {
    const std::string what = b.masks_ok && b.cells_ok ? "cells and masks"
                             : b.masks_ok             ? "light masks"
                             : b.cells_ok             ? "Voronoi cells"
                                                      : "env map";
    s += fmt::format(
        "<figure class=\"envfig\" id=\"{}-basis\"><div class=\"overlay\">{}", sec,
        img_tag(png_data_uri(png_bytes(basis_picture(b))), sec + " env map with " + what,
                fmt::format(" width=\"{}\" class=\"map\"", std::max(b.OW, 1))));
    s += fmt::format(
        "<svg class=\"dirs\" id=\"{}-directions\" viewBox=\"0 0 360 180\" "
        "preserveAspectRatio=\"none\">\n{}</svg></div>\n",
        sec, direction_dots(b));
    std::string cap = fmt::format("{} ({}x{} working resolution, tone-mapped)", what, b.W, b.H);
    if (b.cells_ok) cap += "; white lines: Voronoi cell borders";
    if (!b.dirs.empty()) cap += fmt::format("; dots: the {} light directions", b.dirs.size());
    s += "<figcaption>" + esc(cap) + "</figcaption>";
    if (b.masks_ok) s += mask_legend(b);
    s += "</figure>\n";
  }
  if (!b.cells_why.empty()) s += placeholder("Voronoi cells", b.cells_why);
  if (!b.masks_why.empty()) s += placeholder("light masks", b.masks_why);
  if (!b.dir_why.empty()) s += placeholder("light directions", b.dir_why);
  // The cells as the voronoi stage draws them.
  const auto preview = b.cells_out ? run.artifact(b.cells_out->node, "preview") : std::nullopt;
  const auto preview_path = preview ? run.path(*preview) : std::nullopt;
  if (preview_path) {
    const std::string pub = run.published_path(*preview);
    s += "<figure class=\"cellsfig\" id=\"" + sec + "-cells\">" +
         image_or_placeholder(*preview_path, sec + " " + preview->file) + "<figcaption>" +
         preview->file + " as the voronoi stage draws it (thesis figs. 4.7, 5.12)" +
         (pub.empty() ? std::string() : ": " + run.link(pub)) + "</figcaption></figure>\n";
  } else if (preview) {
    s += placeholder(preview->file, run.why_missing(*preview));
  }
  return s;
}

}  // namespace relight::report
