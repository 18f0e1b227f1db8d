// `relight-pipeline bench office`: the accuracy table of the office-room methods (issue 6,
// item 3). It synthesises a small office-room capture (synth --kind office_room: nine
// conditions, Program-mode brackets, mirror-ball probes, ground truth), writes one pipeline
// manifest per method (variants of pipelines/office_room.yaml: the find_lights method and the
// optimise stage differ), plans and runs each through the real planner and executor against
// one shared cache (so the HDR merges, scaling and subtraction run once), and reads back
//  - accuracy: metrics_<env>.json of the truth evaluation (relative RMSE against the analytic
//    scene, inside the object mask, over every rotation),
//  - stability: the relative change of the relit object between the rotations 0 and 2 degrees
//    (thesis figure 5.29), next to the true change with the same per-frame factors the
//    method's frames carry (frames.json "scale": its normalisation), so like is compared with
//    like whatever --normalise,
//  - time: the wall time of the method's own nodes (lights, cells, basis, optimise, relight)
//    per env map.
// Prints a markdown table and writes it as CSV.
#include <fmt/format.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "bench/bench.h"
#include "core/executor.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "plan/common.h"
#include "stages/frames.h"
#include "synth/captures.h"
#include "synth/envmaps.h"
#include "synth/scene.h"
#include "synth/truth.h"

namespace relight::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct OfficeBenchOptions {
  std::string size = "64x48";
  int probe_width = 128;
  int ball_size = 96;
  int working_width = 64;
  std::vector<std::string> envmaps;  // empty: <envmap_dir>/*.hdr|exr + synth sky and studio
  std::string envmap_dir;            // empty: the repository's captures/envmaps (found_envmap_dir)
  std::string work;  // empty: a fresh folder under the system temp dir, removed afterwards
  std::string csv = "office_accuracy.csv";
  std::vector<double> angles = {0.0, 2.0, 90.0, 180.0, 270.0};
  std::vector<std::string> methods;  // empty: all
  std::string normalise = "none";  // the truth of an office room is radiometric (see --normalise)
  bool noise = true;
  int jobs = 2;
};

struct Method {
  const char* name;
  const char* label;
  const char* stages;      // the pipeline manifest's stages block (YAML flow mappings)
  bool by_default = true;  // in the table when --methods is not given
};

// The variants of pipelines/office_room.yaml (same hdr_merge and probe_unwrap params).
constexpr Method kMethods[] = {
    {"voronoi_manual", "Voronoi, manual directions", "  find_lights: {method: manual}\n"},
    {"voronoi_importance", "Voronoi, importance sampling + k-means",
     "  find_lights: {method: importance, samples: 4096, clusters: 1}\n"},
    {"voronoi_centroid", "Voronoi, energy centroid",
     "  find_lights: {method: energy, direction: centroid}\n"},
    {"masks", "masks (auto set), no optimisation",
     "  find_lights: {method: masks, mask_set: auto}\n"},
    {"masks_original", "masks + original-space optimisation (irradiance of the probes' light)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: original, solver: nnls}\n"},
    {"masks_original_thesis_as_written",
     "masks + eq. 5.12 as the thesis wrote it (eq. 5.9 weights, literal x_k)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  lighting_basis: {units: envmap}\n"
     "  optimise: {space: original, solver: nnls, objective: thesis, rescale: none}\n"},
    {"masks_original_thesis", "masks + eq. 5.12 rescaled (x_k |M_k|, probe units)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: original, solver: nnls, objective: thesis}\n"},
    {"masks_original_radiance",
     "masks + original-space optimisation (radiance L2 of the probes' light)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: original, solver: nnls, objective: radiance}\n",
     false},
    {"masks_original_sphere", "masks + original-space optimisation (irradiance, all normals)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: original, solver: nnls, normals: sphere}\n",
     false},
    {"masks_pca", "masks + PCA-space optimisation (eq. 2.9, irradiance)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: pca, solver: nnls}\n"},
    {"masks_pca_thesis", "masks + PCA-space optimisation (eq. 2.9 on eq. 5.12)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: pca, solver: nnls, objective: thesis}\n"},
    {"probes_original", "probe projection (optimise basis probes)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {basis: probes, space: original, solver: nnls}\n"},
    {"masks_thesis_units", "masks, eq. 5.9 weights as written (units envmap)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  lighting_basis: {units: envmap}\n"},
};

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

/// Relative RMS change ||b - a|| / ||a|| over the pixels where mask > 0.5.
double relative_change(const Image& a, const Image& b, const Image& mask) {
  double num = 0.0, den = 0.0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (!mask.empty() && mask.at(x, y, 0) <= 0.5f) continue;
      for (int c = 0; c < std::min(a.channels, 3); ++c) {
        const double d = static_cast<double>(b.at(x, y, c)) - a.at(x, y, c);
        num += d * d;
        den += static_cast<double>(a.at(x, y, c)) * a.at(x, y, c);
      }
    }
  return den > 0.0 ? std::sqrt(num / den) : 0.0;
}

/// `im` times `f`.
Image scaled(Image im, double f) {
  for (float& v : im.data) v = static_cast<float>(v * f);
  return im;
}

std::string yaml_path(const fs::path& p) { return json(fs::absolute(p).string()).dump(); }

/// The folder of bundled env maps when --envmap-dir is not given, whatever the cwd: the source
/// tree this binary was built from (RELIGHT_SOURCE_DIR), then beside the executable (bin/ in a
/// build folder of the checkout: ../../captures/envmaps, or ../captures/envmaps), then the cwd.
/// Throws UserError listing where it looked.
fs::path found_envmap_dir() {
  std::vector<fs::path> tried = {fs::path(RELIGHT_SOURCE_DIR) / "captures" / "envmaps"};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tried.push_back(exe.parent_path().parent_path().parent_path() / "captures" / "envmaps");
    tried.push_back(exe.parent_path().parent_path() / "captures" / "envmaps");
  }
  tried.push_back(fs::current_path() / "captures" / "envmaps");
  std::string list;
  for (const fs::path& d : tried) {
    if (fs::is_directory(d, ec)) return d;
    list += (list.empty() ? "" : ", ") + d.string();
  }
  fail(
      "bench office: no folder of env maps found (looked in {}); give --envmap-dir DIR (a "
      "folder of lat-long .hdr/.exr maps) or --envmaps FILE...",
      list);
}

struct Row {
  std::string method, label, env;
  double mean_rrmse = NAN, max_rrmse = NAN, psnr = NAN, change = NAN, true_change = NAN;
  double method_seconds = 0.0;
  std::string error;
};

/// The methods --methods names (the default ones when it is empty), after checking the other
/// options. Throws UserError for a bad option.
std::vector<const Method*> checked_methods(const OfficeBenchOptions& o, int& width, int& height) {
  if (std::sscanf(o.size.c_str(), "%dx%d", &width, &height) != 2 || width < 16 || height < 16 ||
      width > 4096 || height > 4096)
    fail("bench office --size: expected WxH between 16 and 4096 (e.g. 64x48), found '{}'", o.size);
  if (o.working_width < 8 || o.working_width % 2 != 0)
    fail("bench office --working-width: expected an even width >= 8, found {}", o.working_width);
  if (std::find(o.angles.begin(), o.angles.end(), 0.0) == o.angles.end() ||
      std::find(o.angles.begin(), o.angles.end(), 2.0) == o.angles.end())
    fail("bench office --angles: the list must hold 0 and 2 (the stability measure)");
  std::vector<const Method*> methods;
  for (const Method& m : kMethods)
    if ((o.methods.empty() && m.by_default) ||
        std::find(o.methods.begin(), o.methods.end(), m.name) != o.methods.end())
      methods.push_back(&m);
  if (methods.empty()) {
    std::string names;
    for (const Method& m : kMethods) names += std::string(names.empty() ? "" : ", ") + m.name;
    fail("bench office --methods: none of the names is a method (known: {})", names);
  }
  return methods;
}

/// The env maps given (--envmaps), else every .hdr/.exr of --envmap-dir (or the bundled
/// folder), sorted. Throws UserError when a file or the folder is not there.
std::vector<fs::path> given_envmaps(const OfficeBenchOptions& o) {
  std::vector<fs::path> envs;
  for (const auto& e : o.envmaps) {
    if (!fs::is_regular_file(e))
      fail("bench office --envmaps: {} is not a file (a lat-long .hdr/.exr env map)", e);
    envs.emplace_back(fs::absolute(e));
  }
  if (!envs.empty()) return envs;
  if (!o.envmap_dir.empty() && !fs::is_directory(o.envmap_dir))
    fail("bench office --envmap-dir: {} is not a folder (of lat-long .hdr/.exr env maps)",
         o.envmap_dir);
  const fs::path dir = o.envmap_dir.empty() ? found_envmap_dir() : fs::path(o.envmap_dir);
  for (const auto& f : fs::directory_iterator(dir))
    if (f.path().extension() == ".hdr" || f.path().extension() == ".exr")
      envs.push_back(fs::absolute(f.path()));
  if (envs.empty())
    fail("bench office --envmap-dir: {} holds no .hdr or .exr env map", dir.string());
  std::sort(envs.begin(), envs.end());
  std::fprintf(stderr, "bench office: env maps from %s\n", dir.string().c_str());
  return envs;
}

/// What every method's run shares: the synthetic capture, the env maps and the truth.
struct Setup {
  fs::path work;                    ///< the bench's folder
  fs::path capture;                 ///< the capture manifest
  std::vector<fs::path> envs;       ///< the env maps
  std::vector<std::string> names;   ///< their node-id names (as the planner names them)
  std::vector<double> true_change;  ///< the true relative change under 2 degrees, per env map
  std::vector<Image> truth0, truth2;  ///< the unnormalised truth at 0 and 2 degrees, per env map
  Image mask;                       ///< the object mask
  std::size_t i0 = 0, i2 = 0;       ///< the frames of 0 and 2 degrees
};

/// Writes the capture and the procedural env maps (when no maps were given) and renders the
/// true change under 2 degrees at the working resolution.
Setup make_setup(const OfficeBenchOptions& o, int width, int height, std::vector<fs::path> envs,
                 const fs::path& work) {
  Setup st;
  st.work = work;
  synth::Scene scene = synth::default_scene();
  scene.width = width;
  scene.height = height;
  synth::CaptureOptions co;
  co.probe_width = o.probe_width;
  co.ball_size = o.ball_size;
  co.noise = o.noise;
  const auto summary =
      synth::write_capture(synth::CaptureKind::office_room, scene, co, work / "capture");
  std::fprintf(stderr, "bench office: %s (%s)\n", summary.description.c_str(),
               summary.manifest.string().c_str());
  st.capture = summary.manifest;
  // Env maps: the given ones, else the bundled real ones plus two procedural maps.
  if (o.envmaps.empty()) {
    for (const char* kind : {"sky", "studio"}) {
      const fs::path p = work / fmt::format("synth_{}.exr", kind);
      io::write_image(p, synth::make_envmap(synth::parse_env_kind(kind), 256));
      envs.push_back(p);
    }
  }
  if (envs.size() < 3)
    std::fprintf(stderr, "bench office: only %zu env maps (the table wants three or more)\n",
                 envs.size());
  std::set<std::string> used;
  for (const auto& e : envs) st.names.push_back(plan::env_name(e, used));
  // The true change under 2 degrees (same working-resolution maps as the pipeline).
  const synth::TruthRenderer truth(scene);
  st.mask = truth.mask();
  st.i0 =
      static_cast<std::size_t>(std::find(o.angles.begin(), o.angles.end(), 0.0) - o.angles.begin());
  st.i2 =
      static_cast<std::size_t>(std::find(o.angles.begin(), o.angles.end(), 2.0) - o.angles.begin());
  for (const auto& e : envs) {
    const Image map =
        math::resample_latlong(io::read_image(e), o.working_width, o.working_width / 2);
    const double a2 = 2.0 * math::kPi / 180.0;
    st.truth0.push_back(truth.render(map, 0.0));
    st.truth2.push_back(truth.render(map, a2));
    st.true_change.push_back(relative_change(st.truth0.back(), st.truth2.back(), st.mask));
  }
  st.envs = std::move(envs);
  return st;
}

/// Method `m`'s pipeline for every env map at once, run through the planner and executor
/// (status lines to `log`), and its rows: accuracy, stability and time per env map.
std::vector<Row> run_method(const BenchArgs& args, const OfficeBenchOptions& o, const Setup& st,
                            const Method& m, std::FILE* log) {
  std::string env_list, angle_list;
  for (const auto& e : st.envs) env_list += (env_list.empty() ? "" : ", ") + yaml_path(e);
  for (double a : o.angles) angle_list += fmt::format("{}{}", angle_list.empty() ? "" : ", ", a);
  const fs::path pipe = st.work / fmt::format("pipeline_{}.yaml", m.name);
  std::string y = fmt::format(
      "pipeline: office_room\ndescription: bench office variant {}\nstages:\n"
      "  hdr_merge: {{weighting: hat, domain: linear}}\n  probe_unwrap: {{resolution: [{}, {}]}}\n"
      "{}  background: {{enabled: false}}\nrender:\n  envmaps: [{}]\n"
      "  working_resolution: [{}, {}]\n  rotations: [{}]\n  exposure_stops: 0\n"
      "  normalise: {}\noutputs: {{exr: float, png: false, video: no, "
      "contact_sheet: false}}\n",
      m.name, o.working_width, o.working_width / 2, m.stages, env_list, o.working_width,
      o.working_width / 2, angle_list, o.normalise);
  write_file_atomic(pipe, y);
  std::fprintf(stderr, "bench office: %s ...\n", m.name);
  core::ExecutorOptions opt;
  opt.cache_dir = st.work / "cache";
  opt.out_dir = st.work / "out" / m.name;
  opt.jobs = o.jobs;
  opt.durable = false;
  opt.status_stream = log;
  opt.status_is_tty = false;
  const core::RunSummary run = args.run_pipeline(pipe, st.capture, opt);
  std::fflush(log);
  std::vector<Row> rows;
  for (std::size_t k = 0; k < st.envs.size(); ++k) {
    Row r;
    r.method = m.name;
    r.label = m.label;
    r.env = st.names[k];
    r.true_change = st.true_change[k];
    const std::string& e = st.names[k];
    for (const auto& n : run.nodes) {
      const bool own = n.id == "lights" || n.id == "cells/" + e || n.id == "basis/" + e ||
                       n.id == "optimise/" + e || n.id == "relight/" + e;
      if (own) r.method_seconds += n.seconds;
      if (!n.error.empty() && r.error.empty() &&
          (own || n.id.rfind("truth/", 0) == 0 || n.id.rfind("evaluate/", 0) == 0))
        r.error = n.id + ": " + n.error;
    }
    const fs::path metrics =
        opt.out_dir / (st.envs.size() == 1 ? "metrics.json" : "metrics_" + e + ".json");
    if (!run.ok() && r.error.empty())
      r.error = "run failed (see " + (st.work / "runs.log").string() + ")";
    if (fs::exists(metrics)) {
      const json j = json::parse(read_file_text(metrics));
      r.mean_rrmse = j["summary"].value("mean_relative_rmse", NAN);
      r.max_rrmse = j["summary"].value("max_relative_rmse", NAN);
      r.psnr = j["summary"].value("mean_psnr_db", NAN);
    }
    const fs::path f0 =
        opt.out_dir / "frames" / e / artifacts::frame_file_name(static_cast<int>(st.i0), ".exr");
    const fs::path f2 =
        opt.out_dir / "frames" / e / artifacts::frame_file_name(static_cast<int>(st.i2), ".exr");
    if (fs::exists(f0) && fs::exists(f2)) {
      r.change = relative_change(io::read_image(f0), io::read_image(f2), st.mask);
      // Like with like: the truth's change with the same per-frame factors the method's frames
      // carry (normalise max_channel_sum divides each frame by its own weights' sum; none: 1).
      const auto scale =
          artifacts::read_frame_scales(opt.out_dir / "frames" / e, o.angles.size());
      r.true_change = relative_change(scaled(st.truth0[k], scale[st.i0]),
                                      scaled(st.truth2[k], scale[st.i2]), st.mask);
    }
    rows.push_back(r);
  }
  return rows;
}

/// The table (markdown on stdout: every row, then the means over the env maps per method)
/// and the CSV of the rows, written to `csv_path`.
void write_tables(const std::vector<Row>& rows, const std::vector<const Method*>& methods,
                  const std::string& csv_path) {
  std::string csv =
      "method,env,mean_relative_rmse,max_relative_rmse,mean_psnr_db,change_2deg,true_change_2deg,"
      "method_seconds,error\n";
  std::printf(
      "| method | env map | mean rel. RMSE | max rel. RMSE | PSNR (dB) | change at 2° "
      "(truth) | time (s) |\n|---|---|---|---|---|---|---|\n");
  auto num = [](double v, const char* f) {
    return std::isfinite(v) ? fmt::format(fmt::runtime(f), v) : std::string("–");
  };
  for (const Row& r : rows) {
    std::printf("| %s | %s | %s | %s | %s | %s (%s) | %s |%s\n", r.label.c_str(), r.env.c_str(),
                num(r.mean_rrmse, "{:.4f}").c_str(), num(r.max_rrmse, "{:.4f}").c_str(),
                num(r.psnr, "{:.1f}").c_str(), num(r.change, "{:.4f}").c_str(),
                num(r.true_change, "{:.4f}").c_str(), num(r.method_seconds, "{:.2f}").c_str(),
                r.error.empty() ? "" : (" failed: " + r.error).c_str());
    std::string err = r.error;
    std::replace(err.begin(), err.end(), ',', ';');
    std::replace(err.begin(), err.end(), '\n', ' ');
    csv += fmt::format("{},{},{},{},{},{},{},{:.4f},{}\n", r.method, r.env, r.mean_rrmse,
                       r.max_rrmse, r.psnr, r.change, r.true_change, r.method_seconds, err);
  }
  // Means over the env maps, per method.
  std::printf(
      "\n| method | mean rel. RMSE over maps | mean change at 2° | mean time (s) |\n"
      "|---|---|---|---|\n");
  for (const Method* m : methods) {
    double e = 0, c = 0, t = 0;
    int n = 0;
    for (const Row& r : rows)
      if (r.method == m->name && std::isfinite(r.mean_rrmse)) {
        e += r.mean_rrmse;
        c += std::isfinite(r.change) ? r.change : 0.0;
        t += r.method_seconds;
        ++n;
      }
    if (n > 0)
      std::printf("| %s | %.4f | %.4f | %.2f |\n", m->label, e / n, c / n, t / n);
    else
      std::printf("| %s | – | – | – |\n", m->label);
  }
  write_file_atomic(csv_path, csv);
}

int run_office_bench(const BenchArgs& args, const OfficeBenchOptions& o) {
  assert(args.run_pipeline);
  const auto t_start = std::chrono::steady_clock::now();
  int width = 0, height = 0;
  const std::vector<const Method*> methods = checked_methods(o, width, height);
  // The env maps first, so that a wrong folder fails before any work.
  std::vector<fs::path> envs = given_envmaps(o);
  const bool keep = !o.work.empty();
  const fs::path work =
      keep ? fs::path(o.work)
           : fs::temp_directory_path() /
                 fs::path(temporary_path_beside("relight-bench-office").filename());
  fs::create_directories(work);
  const Setup st = make_setup(o, width, height, std::move(envs), work);

  // One pipeline per method, all env maps at once, through the planner and executor.
  std::FILE* log = std::fopen((work / "runs.log").c_str(), "w");
  if (log == nullptr) fail("bench office: cannot write {}", (work / "runs.log").string());
  std::vector<Row> rows;
  for (const Method* m : methods) {
    const std::vector<Row> mr = run_method(args, o, st, *m, log);
    rows.insert(rows.end(), mr.begin(), mr.end());
  }
  std::fclose(log);

  write_tables(rows, methods, o.csv);
  std::string angle_list;
  for (double a : o.angles) angle_list += fmt::format("{}{}", angle_list.empty() ? "" : ", ", a);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::printf(
      "\nwrote %s; %zu methods x %zu env maps, capture %dx%d, working map %dx%d, angles "
      "[%s] deg; %.1f s in all, peak memory %.0f MB\n",
      o.csv.c_str(), methods.size(), st.envs.size(), width, height, o.working_width,
      o.working_width / 2, angle_list.c_str(), secs, peak_rss_bytes() / 1e6);
  if (!keep) {
    std::error_code ec;
    fs::remove_all(work, ec);
  }
  bool failed = false;
  for (const Row& r : rows) failed = failed || !r.error.empty();
  return failed ? 1 : 0;
}

}  // namespace

int office_bench(const BenchArgs& args) {
  OfficeBenchOptions o;
  CLI::App app(
      "Office-room accuracy table: every method against ground truth on a synthetic "
      "office capture, in several env maps, with the change under a 2-degree rotation "
      "and the time each took.",
      "relight-pipeline bench office");
  app.add_option("--size", o.size, "Capture size WxH")->capture_default_str();
  app.add_option("--probe-width", o.probe_width, "Width of synth's lat-long probes")
      ->capture_default_str();
  app.add_option("--ball-size", o.ball_size, "Mirror-ball image size")->capture_default_str();
  app.add_option("--working-width", o.working_width, "Working env-map width (height: half)")
      ->capture_default_str();
  app.add_option("--envmaps", o.envmaps,
                 "Env maps (default: every .hdr/.exr of --envmap-dir plus synth sky and studio)");
  app.add_option("--envmap-dir", o.envmap_dir,
                 "Folder of real env maps (default: the repository's captures/envmaps, found "
                 "from the build's source tree or beside the executable, whatever the cwd)");
  app.add_option("--angles", o.angles, "Rotations in degrees (must hold 0 and 2)")
      ->capture_default_str();
  app.add_option("--methods", o.methods,
                 "Only these methods: voronoi_manual voronoi_importance voronoi_centroid masks "
                 "masks_original masks_original_thesis_as_written masks_original_thesis masks_pca "
                 "masks_pca_thesis "
                 "probes_original masks_thesis_units (default: all of them), "
                 "masks_original_radiance masks_original_sphere (only when named)");
  app.add_option("--csv", o.csv, "CSV file written")->capture_default_str();
  app.add_option("--normalise", o.normalise,
                 "render.normalise of every method: none (radiometric, the default: the truth "
                 "is the scene in image units) or max_channel_sum (frames divided by their "
                 "weights' sum, which the office room's truth cannot reproduce independently)")
      ->check(CLI::IsMember({"max_channel_sum", "none"}))
      ->capture_default_str();
  app.add_option("--work", o.work, "Keep the capture, pipelines, cache and outputs here");
  app.add_option("-j,--jobs", o.jobs, "Nodes run at once")->capture_default_str();
  app.add_flag(
      "--no-noise", [&o](std::int64_t) { o.noise = false; }, "Noise-free brackets");
  const int rc = parse_bench_args(app, args);
  if (rc >= 0) return rc;
  return run_office_bench(args, o);
}

}  // namespace relight::bench
