// `relight-pipeline bench accuracy` (issue 14, item 2): every mode's methods against an
// independent truth, scenes rendered by Blender Cycles (scripts/cycles/render.py, cached). Per
// mode (light stage, office room, free form) and method it runs the pipeline through the real
// planner and executor (radiometric: `normalise: none`, no background) on every env map and
// rotation of the scene's truth, and reports the relative RMSE inside the object mask
// (absolute and after the best global scale), the brightness (<f, t> / <t, t>), the basis's
// limit (the best non-negative combination of the basis images fitted to the truth itself)
// and the ratio absolute / limit. Free form adds the light directions' angular error.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
#include "bench/cycles_truth.h"
#include "io/image_io.h"
#include "plan/common.h"

namespace relight::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct AccuracyOptions {
  std::vector<std::string> modes = {"light_stage", "office", "free_form"};
  std::string light_stage_scene, office_scene, free_form_scene;  // empty: scripts/cycles/scenes
  std::string light_stage_dir, office_dir, free_form_dir;  // a scene already rendered there
  std::string scripts;  // empty: <source>/scripts/cycles
  std::string blender = "blender";
  std::string cache;  // empty: $XDG_CACHE_HOME or ~/.cache, /relight-pipeline/cycles
  std::string work;   // empty: a temporary folder, removed afterwards
  std::string csv = "accuracy.csv";
  std::string json_out;
  std::vector<std::string> methods;  // empty: all of each mode
  int working_width = 64;
  int jobs = 2;
};

struct Method {
  const char* mode;
  const char* name;
  const char* label;
  const char* stages;
};

constexpr const char* kOfficeCommon =
    "  hdr_merge: {weighting: hat, domain: linear}\n";

constexpr Method kMethods[] = {
    {"light_stage", "point", "Voronoi, point integration",
     "  integrate: {kind: point, intensities: divide}\n"},
    {"light_stage", "gaussian_6", "Voronoi, angular Gaussian sigma 6 deg",
     "  integrate: {kind: gaussian_angular, sigma: 6, intensities: divide}\n"},
    {"light_stage", "gaussian_12", "Voronoi, angular Gaussian sigma 12 deg",
     "  integrate: {kind: gaussian_angular, sigma: 12, intensities: divide}\n"},
    {"light_stage", "gaussian_pixel", "Voronoi, pixel Gaussian variance 300",
     "  integrate: {kind: gaussian_pixel, variance: 300, intensities: divide}\n"},
    // The fitted bases of issue 18 (relit by projecting the map onto the basis functions).
    {"light_stage", "lambertian", "fitted Lambertian + ambient",
     "  integrate: {kind: point, intensities: divide}\n  basis: {kind: lambertian}\n"},
    {"light_stage", "ptm", "fitted biquadratic PTM",
     "  integrate: {kind: point, intensities: divide}\n  basis: {kind: ptm}\n"},
    {"light_stage", "hsh_2", "fitted hemispherical harmonics, order 2",
     "  integrate: {kind: point, intensities: divide}\n  basis: {kind: hsh, order: 2}\n"},
    {"light_stage", "rbf", "radial basis interpolation",
     "  integrate: {kind: point, intensities: divide}\n  basis: {kind: rbf}\n"},
    {"light_stage", "auto", "auto: cross-validation picks the model",
     "  integrate: {kind: point, intensities: divide}\n  basis: {kind: auto}\n"},
    {"office", "voronoi_manual", "Voronoi of the manual light directions",
     "  find_lights: {method: manual}\n"},
    {"office", "voronoi_importance", "Voronoi of importance-sampled lights",
     "  find_lights: {method: importance, samples: 4096, clusters: 1}\n"},
    {"office", "masks", "masks (auto set), no optimisation",
     "  find_lights: {method: masks, mask_set: auto}\n"},
    {"office", "masks_original", "masks + original-space optimisation (the default)",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: original, solver: nnls}\n"},
    {"office", "masks_original_thesis", "masks + eq. 5.12 as written",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: original, solver: nnls, objective: thesis}\n"},
    {"office", "masks_pca", "masks + PCA-space optimisation",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: pca, solver: nnls}\n"},
    {"office", "masks_sphere", "masks + original-space optimisation, every normal",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {space: original, solver: nnls, normals: sphere}\n"},
    {"office", "probes_original", "probe projection",
     "  find_lights: {method: masks, mask_set: auto}\n"
     "  optimise: {basis: probes, space: original, solver: nnls}\n"},
    {"free_form", "point", "highlight directions, point integration",
     "  integrate: {kind: point}\n"},
    {"free_form", "gaussian_20", "highlight directions, angular Gaussian sigma 20 deg",
     "  integrate: {kind: gaussian_angular, sigma: 20}\n"},
};

const char* pipeline_kind(const std::string& mode) {
  return mode == "office" ? "office_room" : mode.c_str();
}

fs::path default_cache() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0')
    return fs::path(x) / "relight-pipeline" / "cycles";
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0')
    return fs::path(h) / ".cache" / "relight-pipeline" / "cycles";
  return fs::temp_directory_path() / "relight-pipeline-cycles";
}

struct Row {
  std::string mode, method, label, env;
  cycles::Score s;
  double limit = NAN;
  double limit_brightness = NAN;  ///< the limit's own <p, t> / <t, t>
  std::string error;
};

/// The basis images of a rendered scene: the light-stage pictures, the free-form pictures,
/// or the office conditions processed as the pipeline does (dark room subtracted from every
/// other condition, the half window from the full one), all noise-free Cycles radiance.
std::vector<Image> basis_images(const std::string& mode, const fs::path& dir) {
  std::vector<Image> basis;
  if (mode == "light_stage") {
    for (int i = 0; fs::exists(dir / "images" / fmt::format("light_{}.exr", i)); ++i)
      basis.push_back(io::read_image(dir / "images" / fmt::format("light_{}.exr", i)));
  } else if (mode == "free_form") {
    for (int i = 0; fs::exists(dir / "truth" / "radiance" / fmt::format("light_{:03}.exr", i));
         ++i)
      basis.push_back(io::read_image(dir / "truth" / "radiance" / fmt::format("light_{:03}.exr", i)));
  } else {
    const json j = json::parse(read_file_text(dir / "truth" / "office_room.json"));
    std::vector<std::string> ids;
    std::map<std::string, Image> raw;
    std::string dark;
    for (const auto& [id, c] : j.at("conditions").items()) {
      ids.push_back(id);
      raw[id] = io::read_image(dir / c.at("radiance").get<std::string>());
      if (c.value("role", "") == "dark_room") dark = id;
    }
    for (const std::string& id : ids) {
      Image im = raw[id];
      const json& c = j["conditions"][id];
      const std::string half = c.value("overlap_of", "");
      for (std::size_t q = 0; q < im.data.size(); ++q) {
        if (id != dark && !dark.empty()) im.data[q] -= raw[dark].data[q];
        if (!half.empty()) im.data[q] -= raw[half].data[q] - (dark.empty() ? 0.f : raw[dark].data[q]);
      }
      basis.push_back(std::move(im));
    }
  }
  if (basis.empty()) fail("bench accuracy: no basis images in {}", dir.string());
  return basis;
}

/// Runs method `m` on the rendered scene `dir` and scores every env map.
std::vector<Row> run_method(const BenchArgs& args, const AccuracyOptions& o, const fs::path& dir,
                            const cycles::Truth& truth, const std::vector<cycles::Score>& limits,
                            const Method& m,
                            const fs::path& work, std::FILE* log) {
  std::string envs, rots;
  for (const auto& e : truth.envs)
    envs += (envs.empty() ? "" : ", ") + json(fs::absolute(e.file).string()).dump();
  for (double r : truth.rotations_deg) rots += fmt::format("{}{}", rots.empty() ? "" : ", ", r);
  const std::string mode = m.mode;
  const fs::path pipe = work / fmt::format("pipeline_{}_{}.yaml", mode, m.name);
  write_file_atomic(
      pipe, fmt::format("pipeline: {}\ndescription: bench accuracy {} {}\nstages:\n{}{}"
                        "  background: {{enabled: false}}\nrender:\n  envmaps: [{}]\n"
                        "  working_resolution: [{}, {}]\n  rotations: [{}]\n"
                        "  exposure_stops: 0\n  normalise: none\noutputs: {{exr: float, png: "
                        "false, video: no, contact_sheet: false}}\n",
                        pipeline_kind(mode), mode, m.name, mode == "office" ? kOfficeCommon : "",
                        m.stages, envs, o.working_width, o.working_width / 2, rots));
  core::ExecutorOptions opt;
  opt.cache_dir = work / "cache";
  opt.out_dir = work / "out" / mode / m.name;
  opt.jobs = o.jobs;
  opt.durable = false;
  opt.status_stream = log;
  opt.status_is_tty = false;
  std::fprintf(stderr, "bench accuracy: %s %s ...\n", mode.c_str(), m.name);
  std::string run_error;
  core::RunSummary run;
  try {
    run = args.run_pipeline(pipe, dir / "capture.yaml", opt);
    for (const auto& n : run.nodes)
      if (!n.error.empty() && run_error.empty()) run_error = n.id + ": " + n.error;
  } catch (const UserError& e) {
    run_error = e.what();
  }
  std::vector<Row> rows;
  std::set<std::string> used;
  for (std::size_t k = 0; k < truth.envs.size(); ++k) {
    Row r{mode, m.name, m.label, truth.envs[k].name, {}, limits[k].absolute, limits[k].brightness,
          run_error};
    const std::string e = plan::env_name(truth.envs[k].file, used);
    std::vector<Image> frames;
    for (std::size_t f = 0; f < truth.rotations_deg.size(); ++f) {
      const fs::path p = opt.out_dir / "frames" / e /
                         artifacts::frame_file_name(static_cast<int>(f), ".exr");
      if (fs::exists(p)) frames.push_back(io::read_image(p));
    }
    if (frames.size() == truth.rotations_deg.size())
      r.s = cycles::score(frames, truth, k);
    else if (r.error.empty())
      r.error = "frames missing under " + (opt.out_dir / "frames" / e).string();
    rows.push_back(r);
  }
  return rows;
}

/// Angular errors (degrees) of the free-form directions found against the true ones.
json direction_errors(const fs::path& dir, const fs::path& highlights) {
  if (!fs::exists(highlights)) return json::object();
  const json h = json::parse(read_file_text(highlights));
  const std::string text = read_file_text(dir / "truth" / "light_directions.txt");
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = 0;
    try {
      v.push_back(std::stod(text.substr(pos), &end));
    } catch (const std::exception&) {
      break;
    }
    pos += end;
  }
  std::vector<double> err;
  for (std::size_t i = 0; i < h.at("lights").size(); ++i) {
    const auto& d = h["lights"][i].at("direction");
    if (3 * i + 3 >= v.size()) break;
    const double a[3] = {d[0].get<double>(), d[1].get<double>(), d[2].get<double>()};
    const double* b = &v[1 + 3 * i];
    const double dot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) /
                       std::sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) *
                                 (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
    err.push_back(std::acos(std::clamp(dot, -1.0, 1.0)) * 180.0 / 3.14159265358979323846);
  }
  if (err.empty()) return json::object();
  std::vector<double> s = err;
  std::sort(s.begin(), s.end());
  double mean = 0.0;
  for (double e : err) mean += e / static_cast<double>(err.size());
  return {{"count", err.size()}, {"median_deg", s[s.size() / 2]}, {"mean_deg", mean},
          {"p90_deg", s[std::min(s.size() - 1, s.size() * 9 / 10)]}, {"max_deg", s.back()},
          {"errors_deg", err}};
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.4f}", v) : "–"; }

int run_accuracy(const BenchArgs& args, const AccuracyOptions& o) {
  assert(args.run_pipeline);
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path src = RELIGHT_SOURCE_DIR;
  cycles::Renderer r;
  r.scripts = o.scripts.empty() ? src / "scripts" / "cycles" : fs::path(o.scripts);
  r.blender = o.blender;
  r.cache = o.cache.empty() ? default_cache() : fs::path(o.cache);
  for (const std::string& mode : o.modes)
    if (mode != "light_stage" && mode != "office" && mode != "free_form")
      fail("bench accuracy --modes: expected light_stage, office or free_form, found '{}'", mode);
  const bool keep = !o.work.empty();
  const fs::path work = keep ? fs::path(o.work)
                             : fs::temp_directory_path() /
                                   fs::path(temporary_path_beside("relight-bench-accuracy").filename());
  fs::create_directories(work);
  std::FILE* log = std::fopen((work / "runs.log").c_str(), "w");
  if (log == nullptr) fail("bench accuracy: cannot write {}", (work / "runs.log").string());
  std::vector<Row> rows;
  json out = {{"modes", json::object()}};
  for (const std::string& mode : o.modes) {
    const std::string given = mode == "light_stage" ? o.light_stage_scene
                              : mode == "office"    ? o.office_scene
                                                    : o.free_form_scene;
    const std::string rendered = mode == "light_stage" ? o.light_stage_dir
                                 : mode == "office"    ? o.office_dir
                                                       : o.free_form_dir;
    const fs::path scene = given.empty() ? r.scripts / "scenes" / (mode + ".yaml") : fs::path(given);
    if (!rendered.empty() && !fs::is_regular_file(fs::path(rendered) / "truth" / "cycles_truth.json"))
      fail("bench accuracy: {} holds no rendered scene (truth/cycles_truth.json)", rendered);
    const fs::path dir = rendered.empty() ? cycles::rendered_scene(r, scene) : fs::path(rendered);
    const cycles::Truth truth = cycles::read_truth(dir);
    const std::vector<Image> basis = basis_images(mode, dir);
    std::vector<cycles::Score> limits;
    for (std::size_t k = 0; k < truth.envs.size(); ++k)
      limits.push_back(cycles::basis_limit_score(basis, truth, k));
    json jm = {{"scene", scene.string()}, {"rendered", dir.string()},
               {"truth_samples", truth.samples}, {"truth_noise", truth.noise},
               {"basis_images", basis.size()}, {"rows", json::array()}};
    for (const Method& m : kMethods) {
      if (m.mode != mode) continue;
      if (!o.methods.empty() &&
          std::find(o.methods.begin(), o.methods.end(), m.name) == o.methods.end())
        continue;
      for (const Row& row : run_method(args, o, dir, truth, limits, m, work, log)) {
        rows.push_back(row);
        jm["rows"].push_back({{"method", row.method}, {"env", row.env},
                              {"absolute", row.s.absolute}, {"scaled", row.s.scaled},
                              {"brightness", row.s.brightness}, {"limit", row.limit},
                              {"best_scale", row.s.best_scale}, {"mean_ratio", row.s.mean_ratio},
                              {"limit_brightness", row.limit_brightness},
                              {"scaled_ratio", row.s.scaled / row.limit},
                              {"error", row.error}});
      }
      if (mode == "free_form")
        jm["directions"] = direction_errors(dir, work / "out" / mode / m.name / "highlights.json");
    }
    out["modes"][mode] = jm;
    std::fprintf(stderr, "bench accuracy: %s truth: %d samples, noise %.4f (relative RMS)\n",
                 mode.c_str(), truth.samples, truth.noise);
  }
  std::fclose(log);
  std::printf("| mode | method | env map | rel. RMSE | after best scale | brightness | "
              "mean ratio | basis limit | limit brightness | ratio to limit | scaled ratio |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::string csv =
      "mode,method,env,absolute,scaled,brightness,limit,mean_ratio,limit_brightness,error\n";
  for (const Row& w : rows) {
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |%s\n", w.mode.c_str(),
                w.label.c_str(), w.env.c_str(), num(w.s.absolute).c_str(),
                num(w.s.scaled).c_str(), num(w.s.brightness).c_str(),
                num(w.s.mean_ratio).c_str(), num(w.limit).c_str(),
                num(w.limit_brightness).c_str(), num(w.s.absolute / w.limit).c_str(),
                num(w.s.scaled / w.limit).c_str(),
                w.error.empty() ? "" : (" failed: " + w.error).c_str());
    std::string err = w.error;
    std::replace(err.begin(), err.end(), ',', ';');
    std::replace(err.begin(), err.end(), '\n', ' ');
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", w.mode, w.method, w.env, w.s.absolute,
                       w.s.scaled, w.s.brightness, w.limit, w.s.mean_ratio, w.limit_brightness,
                       err);
  }
  for (const auto& [mode, jm] : out["modes"].items())
    if (jm.contains("directions") && !jm["directions"].empty())
      std::printf("\nfree form: light directions from the rendered chrome ball, median %.2f deg, "
                  "mean %.2f, 90th percentile %.2f, max %.2f (%d lights)\n",
                  jm["directions"]["median_deg"].get<double>(),
                  jm["directions"]["mean_deg"].get<double>(),
                  jm["directions"]["p90_deg"].get<double>(),
                  jm["directions"]["max_deg"].get<double>(), jm["directions"]["count"].get<int>());
  write_file_atomic(o.csv, csv);
  if (!o.json_out.empty()) write_file_atomic(o.json_out, out.dump(1));
  std::printf("\nwrote %s; %.1f s in all (Cycles renders cached in %s)\n", o.csv.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              r.cache.string().c_str());
  if (!keep) {
    std::error_code ec;
    fs::remove_all(work, ec);
  }
  bool failed = false;
  for (const Row& w : rows) failed = failed || !w.error.empty();
  return failed ? 1 : 0;
}

}  // namespace

int accuracy_bench(const BenchArgs& args) {
  AccuracyOptions o;
  CLI::App app(
      "Every mode's methods against an independent truth rendered by Blender Cycles: "
      "relative RMSE (absolute and after the best global scale), brightness, and the "
      "basis's own limit (best non-negative combination of the basis images).",
      "relight-pipeline bench accuracy");
  app.add_option("--modes", o.modes, "light_stage office free_form (default: all)")
      ->capture_default_str();
  app.add_option("--light-stage-scene", o.light_stage_scene,
                 "Scene description (default scripts/cycles/scenes/light_stage.yaml)");
  app.add_option("--office-scene", o.office_scene, "Scene description (default .../office.yaml)");
  app.add_option("--free-form-scene", o.free_form_scene,
                 "Scene description (default .../free_form.yaml)");
  app.add_option("--light-stage-dir", o.light_stage_dir,
                 "Use this rendered light-stage scene (render.py's --out) instead of rendering");
  app.add_option("--office-dir", o.office_dir, "Use this rendered office scene");
  app.add_option("--free-form-dir", o.free_form_dir, "Use this rendered free-form scene");
  app.add_option("--methods", o.methods, "Only these methods (names as in the CSV)");
  app.add_option("--scripts", o.scripts, "The Cycles scripts (default: the source tree's)");
  app.add_option("--blender", o.blender, "Blender executable")->capture_default_str();
  app.add_option("--cache", o.cache,
                 "Rendered scenes (default ~/.cache/relight-pipeline/cycles)");
  app.add_option("--work", o.work, "Keep pipelines, cache and outputs here");
  app.add_option("--csv", o.csv, "CSV file written")->capture_default_str();
  app.add_option("--json", o.json_out, "Also write every number as JSON here");
  app.add_option("--working-width", o.working_width, "Working env-map width")
      ->capture_default_str();
  app.add_option("-j,--jobs", o.jobs, "Nodes run at once")->capture_default_str();
  const int rc = parse_bench_args(app, args);
  if (rc >= 0) return rc;
  if (o.working_width < 8 || o.working_width % 2 != 0)
    fail("bench accuracy --working-width: expected an even width >= 8, found {}",
         o.working_width);
  return run_accuracy(args, o);
}

}  // namespace relight::bench
