// `relight-pipeline bench tradeoff`: the speed/accuracy trade of the quality presets
// (pipelines/presets/<pipeline>_{draft,standard,final}.yaml), measured on synthetic captures
// with ground truth.
//
// For each capture kind (a light stage and an office room, written by src/synth from one scene)
// and each preset, the bench re-invokes this executable as `run PRESET --capture CAPTURE` with a
// fresh cache (so every time is cold: nothing is shared between presets) and measures, of that
// child process only: wall time (spawn to exit) and peak memory (wait4's ru_maxrss, which
// covers the child and what it waited for, e.g. ffmpeg). Then it compares the relit frames
// (relight/env's relit/, copied from the run's cache by `run --node relight/env --materialise`;
// inside the object mask they are the published frames at image scale 1) with the analytic
// truth inside the object mask (stages::compare_images, the metric of the evaluate stage:
// relative RMSE and PSNR).
//
// Two choices keep the comparison fair:
// * Truth is rendered ONCE per capture from the scene under the env map at its own resolution,
//   not per preset: the pipeline's own truth stage renders at the preset's working resolution,
//   so a coarse preset would be judged against a blurred truth. The capture handed to the
//   presets has its ground_truth section removed, so its planner adds no truth nodes and the
//   measured time is the relighting alone.
// * The runs use render.normalise=none (radiometric frames; truth in the same units through the
//   capture's recorded linear_scale) and the bench's env map and rotation count; everything
//   else is the preset file's.
// * Truth stays at the capture's resolution whatever the preset's render.image_scale: frames
//   of a reduced preset are upsampled bilinearly to it (math::resize_bilinear, as evaluate
//   does), so the error includes what the resolution loses.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "artifacts/frames.h"
#include "artifacts/truth_record.h"
#include "base/error.h"
#include "base/files.h"
#include "bench/bench.h"
#include "io/image_io.h"
#include "manifest/pipeline.h"
#include "math/latlong.h"
#include "math/resize.h"
#include "stages/evaluate.h"
#include "synth/captures.h"
#include "synth/envmaps.h"
#include "synth/scene.h"
#include "synth/raster.h"
#include "synth/truth_rotations.h"

namespace relight::bench {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

/// The presets, cheapest first; ratios are against the last.
constexpr const char* kPresets[] = {"draft", "standard", "final"};
constexpr const char* kBaseline = "final";

struct Options {
  fs::path out = "bench-tradeoff";
  fs::path presets = fs::path(RELIGHT_SOURCE_DIR) / "pipelines" / "presets";
  bool quick = false;
  int lights = 128;
  std::string size = "128x96";
  int env_width = 256;
  std::string env_kind = "studio";
  std::string envmap;
  int rotations = 4;
  int probe_width = 256;
  int ball_size = 128;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::string> captures = {"light_stage", "office_room"};
};

/// One measured run.
struct Result {
  std::string capture, preset;
  fs::path pipeline;
  double image_scale = 1;                 ///< the preset's render.image_scale
  int frame_width = 0, frame_height = 0;  ///< size of the published frames
  double wall_s = 0;
  double peak_rss_mb = 0;
  double mean_rel_rmse = 0, max_rel_rmse = 0, mean_psnr_db = 0;
  int frames = 0;
  double gain = 0;  ///< least-squares gain of the frames against truth (1: same units)
  double vs_final = 0;
  bool on_front = false;
};

/// One synthetic capture, ready for the presets.
struct Capture {
  std::string kind;
  fs::path manifest;   ///< capture.yaml without ground_truth (what the presets see)
  synth::Scene scene;  ///< truth/scene.yaml
  double linear_scale = 1;
};

void parse_size(const std::string& text, int& w, int& h) {
  if (std::sscanf(text.c_str(), "%dx%d", &w, &h) != 2 || w < 8 || h < 8 || w > 8192 || h > 8192)
    fail("bench tradeoff --size: expected WxH between 8 and 8192 (e.g. 128x96), found '{}'", text);
}

/// capture.yaml with its ground_truth section (the key and its indented lines) removed.
std::string without_ground_truth(const std::string& yaml) {
  std::istringstream in(yaml);
  std::string line, outText;
  bool skipping = false;
  while (std::getline(in, line)) {
    if (line.rfind("ground_truth:", 0) == 0) {
      skipping = true;
      continue;
    }
    if (skipping && (line.empty() || line[0] == ' ')) continue;
    skipping = false;
    outText += line + "\n";
  }
  return outText;
}

Capture make_capture(const std::string& kind, const Options& o, const fs::path& dir) {
  synth::Scene scene = synth::default_scene();
  parse_size(o.size, scene.width, scene.height);
  synth::CaptureOptions co;
  co.lights = o.lights;
  co.probe_width = o.probe_width;
  co.ball_size = o.ball_size;
  const auto ck =
      kind == "light_stage" ? synth::CaptureKind::light_stage : synth::CaptureKind::office_room;
  const synth::CaptureSummary s = synth::write_capture(ck, scene, co, dir);
  Capture c;
  c.kind = kind;
  c.manifest = dir / "capture_no_truth.yaml";
  write_file_atomic(c.manifest, without_ground_truth(read_file_text(s.manifest)));
  c.scene = synth::load_scene(dir / "truth" / "scene.yaml");
  c.linear_scale = artifacts::read_linear_scale(dir / "truth" / (kind + ".json"));
  return c;
}

Image rgb(const Image& im) {
  if (im.channels == 3) return im;
  Image out(im.width, im.height, 3);
  for (std::size_t q = 0; q < im.pixel_count(); ++q)
    for (int c = 0; c < 3; ++c)
      out.data[q * 3 + c] = im.data[q * im.channels + std::min(c, im.channels - 1)];
  return out;
}

/// The truth frames of a capture (scene radiance x linear_scale, 0 outside the object).
std::vector<Image> render_truth(const Capture& cap, const Image& env,
                                const std::vector<double>& angles_deg, Image& mask) {
  // Every rotation from one per-pixel transform of the full-resolution map (truth_rotations.h).
  const synth::SurfaceBuffer surface = synth::cast_scene(cap.scene);
  mask = synth::object_mask(surface);
  std::vector<double> angles;
  for (double a : angles_deg) angles.push_back(a * kPi / 180.0);
  std::vector<Image> out = synth::render_rotations(surface, env, angles, "bench envmap");
  for (Image& t : out) {
    for (float& v : t.data) v = static_cast<float>(v * cap.linear_scale);
    t = rgb(t);
  }
  return out;
}

/// Errors of the relit frames in `relit_dir` against `truth` within `mask` (frames of a reduced
/// image scale upsampled bilinearly to the truth's size first); the published frames in
/// `frames_dir` must exist and have the frames' size.
void measure_errors(Result& r, const fs::path& frames_dir, const fs::path& relit_dir,
                    const std::vector<Image>& truth, const Image& mask) {
  double sum_rel = 0, sum_psnr = 0, max_rel = 0, ft = 0, tt = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const fs::path pub = frames_dir / artifacts::frame_file_name(static_cast<int>(k), ".exr");
    if (!fs::exists(pub))
      fail("bench tradeoff: {} ran but did not publish {}", r.preset, pub.string());
    const fs::path f = relit_dir / artifacts::frame_file_name(static_cast<int>(k), ".exr");
    Image frame = rgb(io::read_image(f));
    const io::ImageInfo shown = io::read_image_info(pub);
    if (shown.width != frame.width || shown.height != frame.height)
      fail("bench tradeoff: {} is {}x{}, but the relit frame {} is {}x{}", pub.string(),
           shown.width, shown.height, f.string(), frame.width, frame.height);
    const int w = math::scaled_extent(truth[k].width, r.image_scale);
    const int h = math::scaled_extent(truth[k].height, r.image_scale);
    if (frame.width != w || frame.height != h)
      fail("bench tradeoff: {} is {}x{}, expected {}x{} (the truth {}x{} at image scale {})",
           f.string(), frame.width, frame.height, w, h, truth[k].width, truth[k].height,
           r.image_scale);
    r.frame_width = frame.width;
    r.frame_height = frame.height;
    frame = math::resize_bilinear(frame, truth[k].width, truth[k].height);
    const stages::ImageError e = stages::compare_images(frame, truth[k], &mask);
    if (!std::isfinite(e.relative_rmse) || !std::isfinite(e.psnr_db))
      fail("bench tradeoff: {}: error against truth is not finite", f.string());
    for (std::size_t q = 0; q < mask.pixel_count(); ++q) {
      if (mask.data[q * mask.channels] <= 0.5f) continue;
      for (int c = 0; c < 3; ++c) {
        ft += static_cast<double>(frame.data[q * 3 + c]) * truth[k].data[q * 3 + c];
        tt += static_cast<double>(truth[k].data[q * 3 + c]) * truth[k].data[q * 3 + c];
      }
    }
    sum_rel += e.relative_rmse;
    sum_psnr += e.psnr_db;
    max_rel = std::max(max_rel, e.relative_rmse);
  }
  const double n = static_cast<double>(truth.size());
  r.frames = static_cast<int>(truth.size());
  r.mean_rel_rmse = sum_rel / n;
  r.max_rel_rmse = max_rel;
  r.mean_psnr_db = sum_psnr / n;
  r.gain = tt > 0 ? ft / tt : 0.0;
}

/// On the Pareto front: no other run of the same capture is both faster and more accurate.
void mark_front(std::vector<Result>& results) {
  for (Result& a : results) {
    a.on_front = true;
    for (const Result& b : results)
      if (&a != &b && b.capture == a.capture && b.wall_s < a.wall_s &&
          b.mean_rel_rmse < a.mean_rel_rmse)
        a.on_front = false;
  }
}

std::string csv(const std::vector<Result>& results) {
  std::string s =
      "capture,preset,pipeline,wall_s,time_vs_final,peak_rss_mb,mean_relative_rmse,"
      "max_relative_rmse,mean_psnr_db,frames,pareto,gain_vs_truth,image_scale,frame_size\n";
  for (const Result& r : results)
    s += fmt::format("{},{},{},{:.4f},{:.4f},{:.1f},{:.6g},{:.6g},{:.3f},{},{},{:.4f},{:g},{}x{}\n",
                     r.capture, r.preset, r.pipeline.filename().string(), r.wall_s, r.vs_final,
                     r.peak_rss_mb, r.mean_rel_rmse, r.max_rel_rmse, r.mean_psnr_db, r.frames,
                     r.on_front ? 1 : 0, r.gain, r.image_scale, r.frame_width, r.frame_height);
  return s;
}

std::string markdown(const std::vector<Result>& results) {
  std::string s =
      "| capture | preset | image scale (frames) | wall (s) | time vs final | peak memory (MB) | "
      "mean relative RMSE | max relative RMSE | mean PSNR (dB) | gain vs truth | Pareto front |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Result& r : results)
    s += fmt::format(
        "| {} | {} | {:g} ({}x{}) | {:.2f} | {:.2f}x | {:.0f} | {:.4f} | {:.4f} | {:.1f} | {:.3f} "
        "| {} |\n",
        r.capture, r.preset, r.image_scale, r.frame_width, r.frame_height, r.wall_s, r.vs_final,
        r.peak_rss_mb, r.mean_rel_rmse, r.max_rel_rmse, r.mean_psnr_db, r.gain,
        r.on_front ? "yes" : "no");
  return s;
}

std::string xml_escape(const std::string& t) {
  std::string s;
  for (char c : t) {
    if (c == '&')
      s += "&amp;";
    else if (c == '<')
      s += "&lt;";
    else if (c == '>')
      s += "&gt;";
    else if (c == '"')
      s += "&quot;";
    else
      s += c;
  }
  return s;
}

/// Time (x, log) against mean relative RMSE (y), one colour per capture, each run a labelled
/// point, each capture's Pareto front a line through its front points in time order.
std::string svg(const std::vector<Result>& results, const std::string& title) {
  const double W = 760, H = 460, left = 80, right = 190, top = 50, bottom = 60;
  const double pw = W - left - right, ph = H - top - bottom;
  double tmin = std::numeric_limits<double>::max(), tmax = 0;
  double emin = std::numeric_limits<double>::max(), emax = 0;
  for (const Result& r : results) {
    tmin = std::min(tmin, r.wall_s);
    tmax = std::max(tmax, r.wall_s);
    emin = std::min(emin, std::max(r.mean_rel_rmse, 1e-6));
    emax = std::max(emax, std::max(r.mean_rel_rmse, 1e-6));
  }
  // Both axes logarithmic: times and errors of different captures span decades.
  double lx0 = std::floor(std::log10(std::max(tmin, 1e-3) / 1.2));
  double lx1 = std::ceil(std::log10(std::max(tmax, 1e-3) * 1.2));
  if (lx1 <= lx0) lx1 = lx0 + 1;
  double ly0 = std::floor(std::log10(emin / 1.2));
  double ly1 = std::ceil(std::log10(emax * 1.2));
  if (ly1 <= ly0) ly1 = ly0 + 1;
  auto X = [&](double t) { return left + (std::log10(t) - lx0) / (lx1 - lx0) * pw; };
  auto Y = [&](double e) {
    return top + ph - (std::log10(std::max(e, 1e-6)) - ly0) / (ly1 - ly0) * ph;
  };
  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"24\" font-size=\"15\">{3}</text>\n",
      W, H, left, xml_escape(title));
  // Axes, ticks and grid.
  s += fmt::format(
      "<g class=\"axes\" stroke=\"black\" fill=\"none\"><line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" "
      "y2=\"{1}\"/><line x1=\"{0}\" y1=\"{3}\" x2=\"{0}\" y2=\"{1}\"/></g>\n",
      left, top + ph, left + pw, top);
  for (double d = lx0; d <= lx1 + 1e-9; d += 1) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double t = m * std::pow(10.0, d);
      if (std::log10(t) > lx1 + 1e-9) break;
      const double x = X(t);
      s += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#ddd\"/>"
          "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4:g}</text>\n",
          x, top, top + ph, top + ph + 16, t);
    }
  }
  for (double d = ly0; d <= ly1 + 1e-9; d += 1) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double e = m * std::pow(10.0, d);
      if (std::log10(e) > ly1 + 1e-9) break;
      s += fmt::format(
          "<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#ddd\"/>"
          "<text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\">{5:g}</text>\n",
          left, Y(e), left + pw, left - 6, Y(e) + 4, e);
    }
  }
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">wall time per run, s (log scale, cold "
      "cache)</text>\n"
      "<text x=\"18\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {})\">mean "
      "relative RMSE against truth (log scale)</text>\n",
      left + pw / 2, H - 18, top + ph / 2, top + ph / 2);
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  std::vector<std::string> caps;
  for (const Result& r : results)
    if (std::find(caps.begin(), caps.end(), r.capture) == caps.end()) caps.push_back(r.capture);
  for (std::size_t c = 0; c < caps.size(); ++c) {
    const char* col = colours[c % 4];
    std::vector<const Result*> front;
    for (const Result& r : results)
      if (r.capture == caps[c] && r.on_front) front.push_back(&r);
    std::sort(front.begin(), front.end(),
              [](const Result* a, const Result* b) { return a->wall_s < b->wall_s; });
    std::string pts;
    for (const Result* r : front)
      pts += fmt::format("{:.1f},{:.1f} ", X(r->wall_s), Y(r->mean_rel_rmse));
    s += fmt::format(
        "<polyline class=\"front\" data-capture=\"{}\" points=\"{}\" fill=\"none\" stroke=\"{}\" "
        "stroke-width=\"2\" stroke-dasharray=\"6 3\"/>\n",
        xml_escape(caps[c]), pts, col);
    for (const Result& r : results) {
      if (r.capture != caps[c]) continue;
      const double x = X(r.wall_s), y = Y(r.mean_rel_rmse);
      s += fmt::format(
          "<circle class=\"point\" data-capture=\"{}\" data-preset=\"{}\" data-time=\"{:.4f}\" "
          "data-error=\"{:.6g}\" data-pareto=\"{}\" cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"5\" "
          "fill=\"{}\" stroke=\"{}\" stroke-width=\"2\"/>"
          "<text x=\"{:.1f}\" y=\"{:.1f}\" fill=\"{}\">{}</text>\n",
          xml_escape(r.capture), xml_escape(r.preset), r.wall_s, r.mean_rel_rmse,
          r.on_front ? 1 : 0, x, y, r.on_front ? col : "white", col, x + 8, y - 6, col,
          xml_escape(r.preset));
    }
    const double ly = top + 10 + 40.0 * static_cast<double>(c);
    s += fmt::format(
        "<circle cx=\"{0}\" cy=\"{1:.1f}\" r=\"5\" fill=\"{2}\"/><text x=\"{3}\" y=\"{4:.1f}\">{5}"
        "</text><line x1=\"{6}\" y1=\"{7:.1f}\" x2=\"{8}\" y2=\"{7:.1f}\" stroke=\"{2}\" "
        "stroke-width=\"2\" stroke-dasharray=\"6 3\"/><text x=\"{3}\" y=\"{9:.1f}\">Pareto "
        "front</text>\n",
        left + pw + 20, ly, col, left + pw + 32, ly + 4, xml_escape(caps[c]), left + pw + 15,
        ly + 18, left + pw + 27, ly + 22);
  }
  s += "</svg>\n";
  return s;
}

int run_tradeoff(const Options& o) {
  const fs::path work = fs::absolute(o.out);
  fs::create_directories(work);
  std::vector<int> size(2);
  parse_size(o.size, size[0], size[1]);
  for (const auto& c : o.captures)
    if (c != "light_stage" && c != "office_room")
      fail("bench tradeoff --captures: expected light_stage and/or office_room, found '{}'", c);
  for (const auto& c : o.captures)
    for (const char* p : kPresets)
      if (!fs::exists(o.presets / fmt::format("{}_{}.yaml", c, p)))
        fail("bench tradeoff --presets: {} has no {}_{}.yaml", o.presets.string(), c, p);

  // The env map: procedural (or the user's), at the bench's width, written once.
  Image env;
  if (!o.envmap.empty()) {
    env = rgb(io::read_image(o.envmap));
    if (env.width != o.env_width) env = math::resample_latlong(env, o.env_width, o.env_width / 2);
  } else {
    env = synth::make_envmap(synth::parse_env_kind(o.env_kind), o.env_width);
  }
  const fs::path env_file = work / "env.exr";
  io::write_image(env_file, env);
  std::vector<double> angles;
  for (int k = 0; k < o.rotations; ++k) angles.push_back(360.0 * k / o.rotations);
  const std::string exe = self_exe();

  std::vector<Result> results;
  for (const auto& kind : o.captures) {
    std::fprintf(stderr, "tradeoff: synthesising the %s capture (%s) and its truth...\n",
                 kind.c_str(), o.size.c_str());
    const Capture cap = make_capture(kind, o, work / "captures" / kind);
    Image mask;
    const std::vector<Image> truth = render_truth(cap, env, angles, mask);
    for (const char* preset : kPresets) {
      Result r;
      r.capture = kind;
      r.preset = preset;
      r.pipeline = o.presets / fmt::format("{}_{}.yaml", kind, preset);
      r.image_scale = manifest::load_pipeline(r.pipeline).render.image_scale.value;
      const fs::path run_dir = work / "runs" / (kind + "_" + preset);
      fs::remove_all(run_dir);
      fs::create_directories(run_dir);
      const std::vector<std::string> args = {exe,
                                             "run",
                                             r.pipeline.string(),
                                             "--capture",
                                             cap.manifest.string(),
                                             "--out",
                                             (run_dir / "out").string(),
                                             "--cache",
                                             (run_dir / "cache").string(),
                                             "-j",
                                             std::to_string(o.jobs),
                                             "--set",
                                             "render.envmaps=[" + env_file.string() + "]",
                                             "--set",
                                             fmt::format("render.rotations={}", o.rotations),
                                             "--set",
                                             "render.normalise=none",
                                             "--set",
                                             "render.exposure_stops=0"};
      std::fprintf(stderr, "tradeoff: %s %s ...", kind.c_str(), preset);
      std::fflush(stderr);
      const ChildResult child = run_child(args, run_dir / "run.log");
      const int rc = child.status;
      r.wall_s = child.wall_s;
      r.peak_rss_mb = child.peak_mb;
      std::fprintf(stderr, " %.2f s, %.0f MB\n", r.wall_s, r.peak_rss_mb);
      if (rc != 0)
        fail("bench tradeoff: `run {}` on the {} capture failed (exit {}); its output is in {}",
             r.pipeline.string(), kind, rc, (run_dir / "run.log").string());
      // The relit object frames (relight/env's relit/, what evaluate compares), copied out of
      // the run's cache by a second, untimed child (every node cached): at a reduced image scale
      // the published frames' silhouette pixels blend in the composited background, which is
      // not the object's error.
      std::vector<std::string> mat = args;
      for (const char* a : {"--node", "relight/env", "--materialise"}) mat.emplace_back(a);
      mat.push_back((run_dir / "relit").string());
      mat.emplace_back("--no-report");
      // The object-only frames are made only on request (relight.object_frames).
      mat.insert(mat.end(), {"--set", "stages.relight={object_frames: true}"});
      if (run_child(mat, run_dir / "materialise.log").status != 0)
        fail("bench tradeoff: copying relight/env's frames of `run {}` failed; see {}",
             r.pipeline.string(), (run_dir / "materialise.log").string());
      measure_errors(r, run_dir / "out" / "frames" / "env",
                     run_dir / "relit" / "relight" / "env" / "relit", truth, mask);
      results.push_back(r);
    }
  }
  for (Result& r : results)
    for (const Result& b : results)
      if (b.capture == r.capture && b.preset == kBaseline) r.vs_final = r.wall_s / b.wall_s;
  mark_front(results);

  write_file_atomic(work / "tradeoff.csv", csv(results));
  write_file_atomic(
      work / "tradeoff.svg",
      svg(results, fmt::format("Quality presets: time vs error ({} images, {} rotations)", o.size,
                               o.rotations)));
  std::printf(
      "bench tradeoff: %s images, light stage %d lights, env map %s %dx%d, %d rotations, "
      "-j %d; cold cache per run; peak memory = the run's own process (wait4 ru_maxrss)\n\n",
      o.size.c_str(), o.lights, o.envmap.empty() ? o.env_kind.c_str() : o.envmap.c_str(), env.width,
      env.height, o.rotations, o.jobs);
  std::fputs(markdown(results).c_str(), stdout);
  std::printf("\nwrote %s and %s\n", (work / "tradeoff.csv").c_str(),
              (work / "tradeoff.svg").c_str());
  return 0;
}

}  // namespace

int tradeoff_bench(const BenchArgs& args) {
  Options o;
  CLI::App app{
      "Speed/accuracy trade of the quality presets (pipelines/presets/<pipeline>_{draft,"
      "standard,final}.yaml) on synthetic light-stage and office-room captures: each preset runs "
      "as `relight-pipeline run` in a child process with a fresh cache; prints wall time, the "
      "ratio to 'final', peak memory and error against the analytic truth, and writes "
      "tradeoff.csv and tradeoff.svg (the Pareto front) to --out.",
      "bench tradeoff"};
  app.add_option("--out", o.out, "Folder for captures, runs, tradeoff.csv and tradeoff.svg")
      ->capture_default_str();
  app.add_option("--presets", o.presets, "Folder of the preset pipeline files")
      ->capture_default_str();
  app.add_flag("--quick", o.quick,
               "Small sizes for tests: 48x32 images, 128 lights, 64x32 env map, 2 rotations");
  app.add_option("--size", o.size, "Image size WxH of both captures")->capture_default_str();
  app.add_option("--lights", o.lights, "Light-stage lights")
      ->check(CLI::Range(2, 4096))
      ->capture_default_str();
  app.add_option("--env-width", o.env_width, "Env map width (height = width/2)")
      ->check(CLI::Range(8, 8192))
      ->capture_default_str();
  app.add_option("--env", o.env_kind, "Procedural env map: sky, sun, studio, uniform")
      ->capture_default_str();
  app.add_option("--envmap", o.envmap, "A lat-long env map file instead of --env");
  app.add_option("--rotations", o.rotations, "Rotations (frames) per run")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--probe-width", o.probe_width, "Office room: width of the synthetic probes")
      ->check(CLI::Range(8, 8192))
      ->capture_default_str();
  app.add_option("--ball-size", o.ball_size, "Office room: mirror-ball image size")
      ->check(CLI::Range(8, 8192))
      ->capture_default_str();
  app.add_option("-j,--jobs", o.jobs, "Jobs of each run (default: the number of CPUs)")
      ->check(CLI::PositiveNumber);
  app.add_option("--captures", o.captures, "Capture kinds: light_stage, office_room")
      ->delimiter(',')
      ->capture_default_str();
  const int rc = parse_bench_args(app, args);
  if (rc >= 0) return rc;
  if (o.quick) {
    if (app.count("--size") == 0) o.size = "48x32";
    if (app.count("--lights") == 0) o.lights = 128;
    if (app.count("--env-width") == 0) o.env_width = 64;
    if (app.count("--rotations") == 0) o.rotations = 2;
    if (app.count("--probe-width") == 0) o.probe_width = 64;
    if (app.count("--ball-size") == 0) o.ball_size = 32;
  }
  if (o.env_width % 2 != 0)
    fail("bench tradeoff --env-width: expected an even width, found {}", o.env_width);
  return run_tradeoff(o);
}

}  // namespace relight::bench
