// `relight-pipeline synth`: synthetic captures with analytic ground truth (DESIGN "Synthetic
// captures"), truth images, procedural env maps and the renderer benchmark.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "base/error.h"
#include "cli/app.h"
#include "io/image_io.h"
#include "math/sphere.h"
#include "synth/bench.h"
#include "synth/captures.h"
#include "synth/envmaps.h"
#include "synth/scene.h"
#include "synth/truth.h"

namespace relight::cli {
namespace {

// "64" -> 64x64, "1312x864" -> 1312x864.
void parse_size(const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  const int n = std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra);
  if (n == 1) {
    h = w;
  } else if (!(n == 3 && (x == 'x' || x == 'X'))) {
    fail("synth --size: expected N or WxH (e.g. 64 or 1312x864), found '{}'", text);
  }
  if (w < 1 || h < 1 || w > 16384 || h > 16384) {
    fail("synth --size: expected sizes between 1 and 16384, found '{}'", text);
  }
  width = w;
  height = h;
}

synth::Scene load_scene_option(const std::string& path) {
  return path.empty() ? synth::default_scene() : synth::load_scene(path);
}

}  // namespace

void add_synth_verb(CLI::App& app, int& exit_code) {
  struct Options {
    std::string kind, scene, out, size;
    long long seed = -1;
    synth::CaptureOptions capture;
    bool no_noise = false;
    // truth
    std::string envmap, truth_out, truth_method = "grid";
    double rotation_deg = 0.0;
    int max_env_width = 0, grid = 128;
    // envmap
    std::string env_kind, env_out;
    int env_width = 256;
    // bench
    synth::SynthBenchOptions bench;
    std::string bench_env = "studio";
  };
  auto o = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand(
      "synth",
      "Write a synthetic capture with analytic ground truth: DIR/capture.yaml, its images, and "
      "DIR/truth/ (the scene file and what the pipeline must not see). Also: `synth truth` "
      "(the true relit image), `synth envmap` (procedural env maps), `synth bench`.");
  verb->require_subcommand(0, 1);
  verb->add_option("--kind", o->kind, "light_stage, office_room or free_form");
  verb->add_option("--scene", o->scene, "Scene YAML (schemas/scene.schema.json); default: egg");
  verb->add_option("--out", o->out, "Output folder");
  verb->add_option("--seed", o->seed, "Seed of every random choice (default: the scene's)")
      ->check(CLI::Range(0LL, 2147483647LL));
  verb->add_option("--size", o->size, "Image size N or WxH (default: the scene's)");
  verb->add_option("--lights", o->capture.lights, "light_stage: number of lights")
      ->capture_default_str();
  verb->add_option("--light-distance", o->capture.light_distance,
                   "light_stage, free_form: near lights, point lights at this distance (world "
                   "units) from the origin instead of directional lights")
      ->check(CLI::NonNegativeNumber);
  verb->add_option("--conditions", o->capture.conditions, "free_form: number of light positions")
      ->capture_default_str();
  verb->add_option("--probe-width", o->capture.probe_width, "office_room: lat-long probe width")
      ->capture_default_str();
  verb->add_option("--ball-size", o->capture.ball_size, "office_room: mirror-ball image size")
      ->capture_default_str();
  verb->add_flag("--no-noise", o->no_noise, "No shot/read noise in LDR pictures");
  verb->add_flag("--raw", o->capture.raw,
                 "office_room: brackets as camera RAW files (12-bit Bayer DNGs, exposure in "
                 "their metadata)");
  verb->callback([o, verb, &exit_code] {
    if (!verb->get_subcommands().empty()) return;
    if (o->kind.empty() || o->out.empty()) {
      fail(
          "synth: expected --kind light_stage|office_room|free_form and --out DIR (or a "
          "subcommand: truth, envmap, bench)");
    }
    const synth::CaptureKind kind = synth::parse_capture_kind(o->kind);
    synth::Scene scene = load_scene_option(o->scene);
    if (!o->size.empty()) parse_size(o->size, scene.width, scene.height);
    if (o->seed >= 0) scene.seed = static_cast<std::uint64_t>(o->seed);
    o->capture.noise = !o->no_noise;
    const synth::CaptureSummary s = synth::write_capture(kind, scene, o->capture, o->out);
    std::printf("wrote %s (%s, %d files)\n", s.manifest.string().c_str(), s.description.c_str(),
                s.images);
    exit_code = 0;
  });

  CLI::App* truth = verb->add_subcommand(
      "truth",
      "Write the true relit image (linear EXR, 0 outside the object) of a scene "
      "under an env map rotated about y");
  truth->add_option("--scene", o->scene, "Scene YAML (default: the built-in egg)");
  truth->add_option("--envmap", o->envmap, "Lat-long env map (EXR, HDR, PFM)")->required();
  truth->add_option("--rotation", o->rotation_deg, "Rotation about y in degrees")
      ->capture_default_str();
  truth->add_option("--out", o->truth_out, "Output EXR")->required();
  truth->add_option("--size", o->size, "Image size N or WxH (default: the scene's)");
  truth
      ->add_option("--max-env-width", o->max_env_width,
                   "Resample wider env maps to this width first (0: never)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65536));
  truth->add_option("--method", o->truth_method, "grid (fast) or exact (per pixel)")
      ->capture_default_str()
      ->check(CLI::IsMember({"grid", "exact"}));
  truth->add_option("--grid", o->grid, "Normal-grid size of the grid method")
      ->capture_default_str()
      ->check(CLI::Range(8, 2048));
  truth->callback([o, &exit_code] {
    synth::Scene scene = load_scene_option(o->scene);
    if (!o->size.empty()) parse_size(o->size, scene.width, scene.height);
    if (!std::isfinite(o->rotation_deg)) {
      fail("synth truth --rotation: expected a finite angle in degrees, found {}", o->rotation_deg);
    }
    const Image env = io::read_image(o->envmap);
    synth::TruthOptions to;
    to.max_env_width = o->max_env_width;
    to.method = o->truth_method == "exact" ? synth::EnvMethod::exact : synth::EnvMethod::grid;
    to.grid_size = o->grid;
    const Image img =
        synth::truth_image(scene, env, o->rotation_deg * math::kPi / 180.0, to, o->envmap);
    io::write_image(o->truth_out, img);
    std::printf("wrote %s (%dx%d, scene '%s', rotation %g deg)\n", o->truth_out.c_str(), img.width,
                img.height, scene.name.c_str(), o->rotation_deg);
    exit_code = 0;
  });

  CLI::App* env = verb->add_subcommand("envmap", "Write a procedural lat-long env map");
  env->add_option("--kind", o->env_kind, "uniform, sky, sun, studio or single_pixel")->required();
  env->add_option("--width", o->env_width, "Width (height = width / 2)")->capture_default_str();
  env->add_option("--out", o->env_out, "Output file (.exr, .hdr, .pfm)")->required();
  env->callback([o, &exit_code] {
    const Image map = synth::make_envmap(synth::parse_env_kind(o->env_kind), o->env_width);
    io::write_image(o->env_out, map);
    std::printf("wrote %s (%s, %dx%d)\n", o->env_out.c_str(), o->env_kind.c_str(), map.width,
                map.height);
    exit_code = 0;
  });

  CLI::App* bench = verb->add_subcommand(
      "bench",
      "Time brute-force (per pixel) vs normal-grid env integration and print the "
      "ratio and the grid's error");
  bench->add_option("--size", o->bench.size, "Image size (square)")->capture_default_str();
  bench->add_option("--env-width", o->bench.env_width, "Env map width")->capture_default_str();
  bench->add_option("--env", o->bench_env, "Procedural env map kind")->capture_default_str();
  bench->add_option("--grid", o->bench.grid_size, "Normal-grid size")->capture_default_str();
  bench->callback([o, &exit_code] {
    o->bench.env = synth::parse_env_kind(o->bench_env);
    const synth::SynthBenchResult r = synth::run_synth_bench(o->bench);
    std::printf("%s", r.table().c_str());
    exit_code = 0;
  });
}

}  // namespace relight::cli
