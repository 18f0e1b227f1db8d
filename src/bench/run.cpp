// `relight-pipeline bench run`: the user's whole job, timed as the user runs it (issue 16).
//
// Three cases, each a `relight-pipeline run` of the repository's pipeline in a child process
// (this executable again), first with an empty cache (cold) and then again on the same cache
// (warm): wall time, CPU time (user + system of the child and what it waited for: ffmpeg),
// peak resident memory (wait4 ru_maxrss), the bytes the cache and --out hold after the run,
// the load average when it started, and the per-node seconds of the cold run (OUT/run.json).
//  * light stage, thesis size: the bench writes a capture of 8-bit PNGs (default 253 lights,
//    1312x864, a Lambertian ellipsoid covering ~42% of the frame, lit from Fibonacci
//    directions) and runs pipelines/light_stage.yaml with --rotations and --working;
//  * office room: `synth --kind office_room` (the README accuracy table's size) and
//    pipelines/office_room.yaml;
//  * synth with truth: `synth --kind light_stage` (ground truth included) and
//    pipelines/light_stage.yaml, which then renders the truth and evaluates against it.
// Beside each light-stage run, the bare relight product of the same stack and weights (mapped
// from the run's cache, frames handed to a sink that drops them) is timed in this process: the
// ratio whole-run / product is the overhead of everything that is not the maths.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "artifacts/stack.h"
#include "artifacts/weights.h"
#include "base/error.h"
#include "base/files.h"
#include "base/strings.h"
#include "bench/bench.h"
#include "io/image_io.h"
#include "stages/relight.h"

namespace relight::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Options {
  std::string size = "1312x864";
  int lights = 253;
  int rotations = 360;
  std::string working = "512x256";
  double object = 0.42;
  std::vector<std::string> cases = {"thesis", "office", "synth"};
  std::string office_size = "48x36";
  std::string synth_size = "64x48";
  int synth_lights = 253;
  int jobs = 2;
  fs::path work;
  fs::path pipelines = fs::path(RELIGHT_SOURCE_DIR) / "pipelines";
  bool quick = false;
};

void parse_size(const std::string& text, int& w, int& h, const char* option) {
  if (std::sscanf(text.c_str(), "%dx%d", &w, &h) != 2 || w < 8 || h < 8)
    fail("bench run {}: expected WxH of at least 8x8, found '{}'", option, text);
}

/// The 8-bit capture: an ellipsoid with semi-axes (a, b) in the frame chosen so it covers
/// `object` of it, a smooth colour texture, Lambertian under each light (from_object
/// directions on a Fibonacci sphere), gamma 2.2, black outside; written on every core.
fs::path write_light_stage_capture(const fs::path& dir, int w, int h, int lights, double object) {
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "masks");
  const double b = 0.45 * h, a = std::min(0.49 * w, object * w * h / (3.14159265358979 * b));
  const double cx = w / 2.0, cy = h / 2.0;
  const std::size_t p = static_cast<std::size_t>(w) * h;
  std::vector<float> normal(p * 3, 0.0f), albedo(p * 3, 0.0f);
  std::vector<std::uint8_t> mask(p * 3, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double X = (x + 0.5 - cx) / a, Y = (cy - y - 0.5) / b, r2 = X * X + Y * Y;
      if (r2 >= 1) continue;
      const std::size_t q = static_cast<std::size_t>(y) * w + x;
      const double Z = std::sqrt(1 - r2);
      normal[3 * q] = static_cast<float>(X), normal[3 * q + 1] = static_cast<float>(Y);
      normal[3 * q + 2] = static_cast<float>(Z);
      for (int c = 0; c < 3; ++c)
        albedo[3 * q + c] = static_cast<float>(
            0.55 + 0.3 * std::sin(0.031 * x + 2.1 * c) * std::cos(0.027 * y - 1.3 * c));
      mask[3 * q] = mask[3 * q + 1] = mask[3 * q + 2] = 255;
    }
  io::write_rgb8_png(dir / "masks" / "object.png", mask.data(), w, h, 1);
  std::vector<std::array<double, 3>> dirs(static_cast<std::size_t>(lights));
  std::string text = fmt::format("{}\n", lights);
  for (int i = 0; i < lights; ++i) {
    const double z = 1 - (2.0 * i + 1) / lights, r = std::sqrt(1 - z * z);
    const double phi = i * 2.39996322972865332;
    dirs[static_cast<std::size_t>(i)] = {r * std::cos(phi), z, r * std::sin(phi)};
    text += fmt::format("{:.9f} {:.9f} {:.9f}\n", dirs[i][0], dirs[i][1], dirs[i][2]);
  }
  write_file_atomic(dir / "light_directions.txt", text);
  std::vector<std::uint8_t> lut(4097);
  for (int k = 0; k <= 4096; ++k)
    lut[static_cast<std::size_t>(k)] =
        static_cast<std::uint8_t>(std::lround(255 * std::pow(k / 4096.0, 1 / 2.2)));
  std::atomic<int> next{0};
  auto worker = [&] {
    std::vector<std::uint8_t> img(p * 3);
    for (int i = next++; i < lights; i = next++) {
      const auto& l = dirs[static_cast<std::size_t>(i)];
      for (std::size_t q = 0; q < p; ++q) {
        const float* n = &normal[3 * q];
        const float d = std::max(0.0f, static_cast<float>(n[0] * l[0] + n[1] * l[1] + n[2] * l[2]));
        for (int c = 0; c < 3; ++c)
          img[3 * q + c] =
              lut[static_cast<std::size_t>(std::min(1.0f, d * albedo[3 * q + c]) * 4096.0f)];
      }
      io::write_rgb8_png(dir / "images" / fmt::format("light_{}.png", i), img.data(), w, h, 1);
    }
  };
  std::vector<std::thread> pool;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  for (unsigned t = 1; t < cores; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  const fs::path manifest = dir / "capture.yaml";
  write_file_atomic(manifest,
                    fmt::format("capture: bench_light_stage\n"
                                "description: \"bench run: {} lights, {}x{} 8-bit PNG, an "
                                "ellipsoid over {:.0f}% of the frame\"\n"
                                "object_mask: masks/object.png\n"
                                "light_stage:\n"
                                "  directions: light_directions.txt\n"
                                "  convention: from_object\n"
                                "  pattern: images/light_{{i}}.png\n"
                                "  count: {}\n"
                                "  gamma: 2.2\n",
                                lights, w, h, 100.0 * 3.14159265358979 * a * b / (w * h), lights));
  return manifest;
}

std::uint64_t bytes_under(const fs::path& dir) {
  std::uint64_t n = 0;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return 0;
  for (auto e = fs::recursive_directory_iterator(dir, ec); !ec && e != fs::end(e); e.increment(ec))
    if (e->is_regular_file(ec)) n += e->file_size(ec);
  return n;
}

double load_average() {
  double l = NAN;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = NAN;
    std::fclose(f);
  }
  return l;
}

struct Measured {
  ChildResult child;
  std::uint64_t cache_bytes = 0, out_bytes = 0, frames_bytes = 0;
  double load = NAN;
  json run;  // OUT/run.json
};

Measured run_once(const std::vector<std::string>& args, const fs::path& dir,
                  const std::string& log) {
  Measured m;
  m.load = load_average();
  m.child = run_child(args, dir / log);
  if (m.child.status != 0)
    fail("bench run: `{}` failed (exit {}); see {}", join(args, " "), m.child.status,
         (dir / log).string());
  m.cache_bytes = bytes_under(dir / "cache");
  m.out_bytes = bytes_under(dir / "out");
  m.frames_bytes = bytes_under(dir / "out" / "frames");
  m.run = json::parse(read_file_text(dir / "out" / "run.json"));
  return m;
}

/// The first node of run.json whose outputs hold every name in `outputs`.
const json* node_with(const json& run, std::initializer_list<const char*> outputs) {
  for (const auto& n : run["nodes"]) {
    bool all = true;
    for (const char* o : outputs) all = all && n["outputs"].contains(o);
    if (all) return &n;
  }
  return nullptr;
}

/// Seconds of the bare product relight_frames on the run's stack and weights (best of 2).
double product_seconds(const json& run, const fs::path& cache) {
  const json* st = node_with(run, {"stack.rla"});
  const json* wt = node_with(run, {"weights.rla", "weights.json"});
  if (st == nullptr || wt == nullptr) return NAN;
  auto obj = [&](const json& n, const char* o) {
    return cache / "objects" / n["outputs"][o].get<std::string>();
  };
  std::optional<fs::path> pixels;
  if ((*st)["outputs"].contains("pixels.rla")) pixels = obj(*st, "pixels.rla");
  const artifacts::Stack stack = artifacts::Stack::map_file(obj(*st, "stack.rla"), pixels);
  const artifacts::StackView v = stack.view();
  const stages::FrameWeights fw = stages::frame_weights(
      artifacts::read_weights(obj(*wt, "weights.rla"), obj(*wt, "weights.json")), {});
  double best = INFINITY;
  for (int rep = 0; rep < 2; ++rep) {
    float sink = 0;
    const auto t0 = std::chrono::steady_clock::now();
    stages::relight_frames(v, fw, stages::default_block_bytes(v),
                           [&](int, int, const float* f) { sink += f[0]; });
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                              .count());
    if (!std::isfinite(sink)) std::fputs("", stdout);
  }
  return best;
}

std::string mb(std::uint64_t bytes) { return fmt::format("{:.0f}", bytes / 1e6); }

struct Case {
  std::string name, what;
  Measured cold, warm;
  double prepare_s = 0, product_s = NAN, stack_mb = 0;
};

void print_case(const Case& c) {
  std::printf("### %s\n\n%s\n\n", c.name.c_str(), c.what.c_str());
  std::printf(
      "| run | wall s | CPU s | peak MB | cache MB | --out MB (frames) | nodes ran | load avg |\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const auto* m : {&c.cold, &c.warm})
    std::printf("| %s | %.1f | %.1f | %.0f | %s | %s (%s) | %d of %d | %.1f |\n",
                m == &c.cold ? "cold cache" : "warm cache", m->child.wall_s, m->child.cpu_s,
                m->child.peak_mb, mb(m->cache_bytes).c_str(), mb(m->out_bytes).c_str(),
                mb(m->frames_bytes).c_str(), m->run.value("ran", 0), m->run.value("total", 0),
                m->load);
  if (std::isfinite(c.product_s))
    std::printf(
        "\nbare relight product of the same stack (%.0f MB) and weights, in this process: %.2f s; "
        "whole cold run / product = %.1fx\n",
        c.stack_mb, c.product_s, c.cold.child.wall_s / c.product_s);
  std::printf("capture prepared in %.1f s (not in the run's time)\n\n", c.prepare_s);
  std::printf("| node (cold run) | kind | s |\n|---|---|---|\n");
  for (const auto& n : c.cold.run["nodes"])
    std::printf("| %s | %s | %.2f |\n", n["id"].get<std::string>().c_str(),
                n["kind"].get<std::string>().c_str(), n["seconds"].get<double>());
  std::printf("\n");
  std::fflush(stdout);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Case run_case(const Options& o, const std::string& kind, const std::string& exe) {
  Case c;
  const fs::path dir = o.work / kind;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto t0 = std::chrono::steady_clock::now();
  fs::path capture, pipeline;
  std::vector<std::string> extra;
  if (kind == "thesis") {
    int w = 0, h = 0, ww = 0, wh = 0;
    parse_size(o.size, w, h, "--size");
    parse_size(o.working, ww, wh, "--working");
    std::fprintf(stderr, "bench run: writing a %d-light %dx%d 8-bit capture...\n", o.lights, w, h);
    capture = write_light_stage_capture(dir / "capture", w, h, o.lights, o.object);
    pipeline = o.pipelines / "light_stage.yaml";
    extra = {"--set", fmt::format("render.working_resolution=[{},{}]", ww, wh)};
    c.name = "Light stage, thesis size";
    c.what = fmt::format(
        "{} lights of {}x{} 8-bit PNG (~{:.0f}% object), {} rotations, working map {}x{}, "
        "pipelines/light_stage.yaml, -j {}",
        o.lights, w, h, 100 * o.object, o.rotations, ww, wh, o.jobs);
  } else {
    const bool office = kind == "office";
    std::vector<std::string> synth = {exe, "synth", "--kind", office ? "office_room" : "light_stage",
                                      "--size", office ? o.office_size : o.synth_size, "--out",
                                      (dir / "capture").string()};
    if (office)
      synth.insert(synth.end(), {"--probe-width", "64", "--ball-size", "64"});
    else
      synth.insert(synth.end(), {"--lights", std::to_string(o.synth_lights)});
    std::fprintf(stderr, "bench run: %s\n", join(synth, " ").c_str());
    const ChildResult s = run_child(synth, dir / "synth.log");
    if (s.status != 0)
      fail("bench run: synth failed (exit {}); see {}", s.status, (dir / "synth.log").string());
    capture = dir / "capture" / "capture.yaml";
    pipeline = o.pipelines / (office ? "office_room.yaml" : "light_stage.yaml");
    c.name = office ? "Office room (synth, with truth)" : "Synthetic light stage with truth";
    c.what = office ? fmt::format("`synth --kind office_room --size {} --probe-width 64 "
                                  "--ball-size 64`, {} rotations, pipelines/office_room.yaml, -j {}",
                                  o.office_size, o.rotations, o.jobs)
                    : fmt::format("`synth --kind light_stage --lights {} --size {}`, {} "
                                  "rotations, pipelines/light_stage.yaml (truth + evaluate), -j {}",
                                  o.synth_lights, o.synth_size, o.rotations, o.jobs);
  }
  c.prepare_s = seconds_since(t0);
  std::vector<std::string> args = {exe,
                                   "run",
                                   pipeline.string(),
                                   "--capture",
                                   capture.string(),
                                   "--out",
                                   (dir / "out").string(),
                                   "--cache",
                                   (dir / "cache").string(),
                                   "-j",
                                   std::to_string(o.jobs),
                                   "--set",
                                   fmt::format("render.rotations={}", o.rotations)};
  args.insert(args.end(), extra.begin(), extra.end());
  std::fprintf(stderr, "bench run: %s (cold)...\n", c.name.c_str());
  c.cold = run_once(args, dir, "cold.log");
  std::fprintf(stderr, "bench run: %s (warm)...\n", c.name.c_str());
  c.warm = run_once(args, dir, "warm.log");
  if (kind != "office") {
    c.product_s = product_seconds(c.cold.run, dir / "cache");
    if (const json* st = node_with(c.cold.run, {"stack.rla"}))
      c.stack_mb = static_cast<double>(fs::file_size(
                       dir / "cache" / "objects" / (*st)["outputs"]["stack.rla"].get<std::string>())) /
                   1e6;
  }
  return c;
}

int run_all(Options o) {
  if (o.quick) {
    o.size = "328x216";
    o.rotations = std::min(o.rotations, 36);
    o.working = "128x64";
    o.synth_size = "32x24";
    o.synth_lights = std::min(o.synth_lights, 64);
  }
  if (o.work.empty()) o.work = fs::temp_directory_path() / "relight-bench-run";
  o.work = fs::absolute(o.work);
  for (const auto& k : o.cases)
    if (k != "thesis" && k != "office" && k != "synth")
      fail("bench run --cases: expected thesis, office and/or synth, found '{}'", k);
  const std::string exe = self_exe();
  std::printf("bench run: whole `relight-pipeline run`s in a child process, %u cores; work in %s\n\n",
              std::max(1u, std::thread::hardware_concurrency()), o.work.string().c_str());
  json all = json::array();
  for (const auto& k : o.cases) {
    const Case c = run_case(o, k, exe);
    print_case(c);
    all.push_back({{"case", k},
                   {"cold_wall_s", c.cold.child.wall_s},
                   {"cold_cpu_s", c.cold.child.cpu_s},
                   {"cold_peak_mb", c.cold.child.peak_mb},
                   {"warm_wall_s", c.warm.child.wall_s},
                   {"cache_bytes", c.cold.cache_bytes},
                   {"out_bytes", c.cold.out_bytes},
                   {"frames_bytes", c.cold.frames_bytes},
                   {"product_s", std::isfinite(c.product_s) ? json(c.product_s) : json()},
                   {"stack_mb", c.stack_mb},
                   {"load", c.cold.load}});
  }
  write_file_atomic(o.work / "bench_run.json", all.dump(1));
  std::printf("wrote %s\n", (o.work / "bench_run.json").string().c_str());
  return 0;
}

}  // namespace

int run_bench(const BenchArgs& args) {
  Options o;
  CLI::App app{
      "Whole `relight-pipeline run`s as a user runs them, cold cache then warm: a thesis-size "
      "light-stage capture of 8-bit images (written by the bench), an office-room capture and a "
      "synthetic light stage with truth (written by synth). Prints wall and CPU time, peak "
      "memory, bytes in the cache and --out, the per-node seconds and the bare relight product "
      "of the same stack and weights.",
      "relight-pipeline bench run"};
  app.add_option("--size", o.size, "Thesis case: image size WxH")->capture_default_str();
  app.add_option("--lights", o.lights, "Thesis case: lights")->capture_default_str();
  app.add_option("--rotations", o.rotations, "Rotations (every case)")->capture_default_str();
  app.add_option("--working", o.working, "Thesis case: working env-map size WxH")
      ->capture_default_str();
  app.add_option("--object", o.object, "Thesis case: fraction of the frame the object covers")
      ->check(CLI::Range(0.05, 0.69))
      ->capture_default_str();
  app.add_option("--cases", o.cases, "Cases: thesis office synth")->capture_default_str();
  app.add_option("--office-size", o.office_size, "Office case: synth --size")
      ->capture_default_str();
  app.add_option("--synth-size", o.synth_size, "Synth case: synth --size")->capture_default_str();
  app.add_option("--synth-lights", o.synth_lights, "Synth case: synth --lights")
      ->capture_default_str();
  app.add_option("-j,--jobs", o.jobs, "Nodes run at once (run -j)")->capture_default_str();
  app.add_option("--work", o.work, "Work folder (default: TMP/relight-bench-run)");
  app.add_option("--pipelines", o.pipelines, "Folder of the pipelines run")->capture_default_str();
  app.add_flag("--quick", o.quick,
               "A small check: 328x216 images, at most 36 rotations, 128x64 working map, synth "
               "32x24 with at most 64 lights");
  if (const int rc = parse_bench_args(app, args); rc >= 0) return rc;
  return run_all(o);
}

}  // namespace relight::bench
