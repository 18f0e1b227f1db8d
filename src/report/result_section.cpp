// The result section of the run report: one per frames node (settings, figures, frames,
// metrics and the upstream stages' automatic choices).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <system_error>

#include "artifacts/frames.h"
#include "base/files.h"
#include "report/figures.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/tables.h"

namespace relight::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string settings(const RunResults& run, const std::string& sec,
                     const std::vector<std::size_t>& anc, const std::string& relight_id,
                     const std::string& frames_id) {
  std::string rows;
  auto row = [&](std::string_view k, const std::string& v_html) {
    rows += "<tr><th>" + esc(k) + "</th><td>" + v_html + "</td></tr>\n";
  };
  if (const auto weights = run.weights_of(anc, relight_id))
    if (const core::Node* w = run.graph().find(weights->node))
      row("weights", fmt::format("node <code>{}</code> (stage {}): {}", esc(w->id), esc(w->kind),
                                 esc(params_text(w->params))));
  const core::Node* r = run.graph().find(relight_id);
  if (r != nullptr) {
    const std::string norm = r->params.value("normalise", std::string("max_channel_sum"));
    const double stops = r->params.value("exposure_stops", 0.0);
    std::string factors;
    auto relit = run.artifact(relight_id, "relit");
    if (!relit) relit = run.artifact(relight_id, "frames");  // the frames stage relights too
    if (auto p = relit ? run.path(*relit) : std::nullopt) {
      std::string why;
      if (auto j = read_json(*p / artifacts::kFrameIndexFile, why); j && j->contains("scale")) {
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
  if (const core::Node* f = run.graph().find(frames_id)) {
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

std::string frames_block(const RunResults& run, const std::string& sec,
                         const std::string& frames_id) {
  std::string s = "<h3>Frames</h3>\n";
  const auto frames = run.artifact(frames_id, "frames");
  if (!frames)
    return s + placeholder("frames", "stage kind of node '" + frames_id + "' writes no frames");
  const auto dir = run.path(*frames);
  if (!dir) return s + placeholder("frames", run.why_missing(*frames));
  const std::string pub = run.published_path(*frames);
  std::vector<fs::path> pngs, videos;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(*dir, ec)) {
    const std::string n = e.path().filename().string();
    const std::string ext = e.path().extension().string();
    if (ext == ".png" && n != artifacts::kContactSheetFile) pngs.push_back(e.path());
    if (ext == ".mp4" || ext == ".webm") videos.push_back(e.path());
  }
  std::sort(pngs.begin(), pngs.end());
  std::sort(videos.begin(), videos.end());
  std::string why;
  std::vector<double> angles;
  if (auto j = read_json(*dir / artifacts::kFrameIndexFile, why); j && j->contains("angles_deg"))
    for (const auto& a : (*j)["angles_deg"])
      angles.push_back(a.is_number() ? a.get<double>() : NAN);
  s += fmt::format("<p>{} frame{}", std::max(angles.size(), pngs.size()),
                   std::max(angles.size(), pngs.size()) == 1 ? "" : "s");
  if (!angles.empty())
    s += fmt::format(", rotations {}° … {}°", num(angles.front()), num(angles.back()));
  if (!pub.empty()) s += ", published in " + run.link(pub, true);
  s += "</p>\n";
  const fs::path sheet = *dir / artifacts::kContactSheetFile;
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
          run.link(rel));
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

}  // namespace

std::string metrics_block(const RunResults& run, const std::string& sec,
                          const std::string& node_id) {
  std::string s = fmt::format("<h4>{}</h4>\n", esc(node_id));
  const auto metrics = run.artifact(node_id, "metrics");
  if (!metrics)
    return s + placeholder("metrics", "stage kind of node '" + node_id + "' writes no metrics");
  const auto p = run.path(*metrics);
  if (!p) return s + placeholder("metrics", run.why_missing(*metrics));
  std::string why;
  const auto j = read_json(*p, why);
  if (!j) return s + placeholder("metrics", why);
  const std::string pub = run.published_path(*metrics);
  if (!pub.empty()) s += "<p>published as " + run.link(pub) + "</p>\n";
  s += "<div class=\"metrics\" id=\"" + sec + "-metrics\">\n" +
       render_metrics_json(*j, sec + "-metrics") + "</div>\n";
  return s;
}

std::string result_section(const RunResults& run, std::size_t fi,
                           std::set<std::string>& shown_metrics) {
  const core::Node& f = run.graph().nodes()[fi];
  std::string name = f.id;
  if (name.rfind("frames/", 0) == 0) name = name.substr(7);
  const std::string sec = "result-" + slug(name);
  const auto anc = run.ancestors(fi);
  std::string relight_id;
  for (std::size_t i : anc)
    if (run.graph().nodes()[i].kind == "relight") {
      relight_id = run.graph().nodes()[i].id;
      break;
    }
  if (relight_id.empty() && f.kind == "frames") relight_id = f.id;  // relights in one pass
  std::string s =
      fmt::format("<section class=\"result\" id=\"{}\"><h2>Result: {}</h2>\n", sec, esc(name));
  s += settings(run, sec, anc, relight_id, f.id);
  const Basis basis = read_basis(run, anc, relight_id);
  s += basis_figure(run, basis, sec);
  s += weights_figures(run, basis, sec);
  s += frames_block(run, sec, f.id);
  // Metrics computed downstream of this result's relight node or of its frames (the frames
  // node relights itself; the object-only relight/<name> beside it feeds the truth metrics).
  std::vector<std::size_t> roots = {fi};
  for (const std::string& id : {relight_id, "relight/" + name})
    if (!id.empty() && run.graph().find(id) != nullptr) roots.push_back(run.graph().index_of(id));
  std::string metrics;
  for (std::size_t i = 0; i < run.graph().nodes().size(); ++i) {
    const core::Node& n = run.graph().nodes()[i];
    if (!run.writes(n, "metrics")) continue;
    const auto a = run.ancestors(i);
    if (std::none_of(roots.begin(), roots.end(), [&](std::size_t r) {
          return std::find(a.begin(), a.end(), r) != a.end();
        }))
      continue;
    shown_metrics.insert(n.id);
    metrics += metrics_block(run, sec + "-" + slug(n.id), n.id);
  }
  if (!metrics.empty()) s += "<h3>Metrics</h3>\n" + metrics;
  // Published JSON of this result's upstream nodes (basis, optimisation): their auto choices.
  for (std::size_t i : anc) {
    const core::Node& n = run.graph().nodes()[i];
    const auto metrics_out = run.artifact(n.id, "metrics");
    for (const auto& o : n.outputs) {
      if (o.size() < 5 || o.substr(o.size() - 5) != ".json" ||
          run.published_path(n.id, o).empty() || (metrics_out && o == metrics_out->file))
        continue;
      const auto p = run.output(n.id, o);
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

}  // namespace relight::report
