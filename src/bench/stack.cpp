// `relight-pipeline bench stack`: building the light-stage stack from 8-bit PNGs (issue 16,
// item 6). On the same files, written once by the bench (a photo-like picture per light:
// smooth shading, texture and noise), it times
//   - OpenCV's own cv::imread of every file, on 1 thread and on T threads (decode alone: the
//     floor any stack builder pays),
//   - the stack stage as it runs in a pipeline (stages::run_stack: threaded checked decode,
//     linearisation through a table, direct writes into the mapped stack.rla), in f32 and
//     with precision auto (the default: the 8-bit codes as they are, with their table),
//   - the stage's former path, kept here as the baseline: io::read_image (decode, convert to
//     float), linearise_gamma (a pow per sample), Stack::set_image into memory, write_stack,
// each best of --repeats, in images per second, with the ratio to imread. The page cache is
// warm for all of them (the files were just written), so the figures are decode and write
// speed, not disk speed. The stage's stacks are checked equal in value to the baseline's, bit
// for bit.
#include <fmt/format.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "artifacts/stack.h"
#include "base/error.h"
#include "base/parallel.h"
#include "bench/bench.h"
#include "io/image_io.h"
#include "stages/background.h"
#include "stages/stack.h"

namespace relight::bench {
namespace {

using Clock = std::chrono::steady_clock;

struct StackBenchOptions {
  int lights = 64;
  int width = 1312;
  int height = 864;
  int repeats = 2;
  int threads = 0;
  double object = 0.42;  // fraction of the picture inside the object mask (0: no mask)
  std::string work;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A photo-like 8-bit BGR picture of light k: Lambert shading of a textured sphere-ish
// surface lit from a light that moves with k, plus sensor noise.
cv::Mat light_picture(const StackBenchOptions& o, int k, std::mt19937& rng) {
  cv::Mat m(o.height, o.width, CV_8UC3);
  const double a = 2.0 * 3.14159265358979 * k / o.lights;
  const double lx = std::cos(a), ly = std::sin(a) * 0.5, lz = 0.7;
  std::normal_distribution<double> noise(0.0, 2.0);
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const double u = 2.0 * x / o.width - 1.0, v = 2.0 * y / o.height - 1.0;
      const double r2 = std::min(1.0, u * u + v * v);
      const double nz = std::sqrt(1.0 - r2);
      const double shade = std::max(0.0, u * lx + v * ly + nz * lz);
      const double tex = 0.6 + 0.4 * std::sin(17 * u) * std::cos(13 * v);
      auto code = [&](double s) {
        return static_cast<unsigned char>(std::clamp(s * 235.0 + noise(rng), 0.0, 255.0));
      };
      m.at<cv::Vec3b>(y, x) = {code(shade * tex * 0.8), code(shade * tex), code(shade * 0.9)};
    }
  return m;
}

std::vector<std::filesystem::path> write_pictures(const StackBenchOptions& o,
                                                  const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> paths(static_cast<std::size_t>(o.lights));
  for_each_index(paths.size(), o.threads, [&](std::size_t k, int) {
    std::mt19937 rng(static_cast<unsigned>(k + 1));
    paths[k] = dir / fmt::format("light_{:04d}.png", k);
    if (!cv::imwrite(paths[k].string(), light_picture(o, static_cast<int>(k), rng)))
      fail("{}: cannot write", paths[k].string());
  });
  return paths;
}

std::filesystem::path write_mask(const StackBenchOptions& o, const std::filesystem::path& dir) {
  // A centred ellipse covering `object` of the picture.
  cv::Mat m(o.height, o.width, CV_8UC1, cv::Scalar(0));
  const double s = std::sqrt(o.object * 4.0 / 3.14159265358979);
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const double u = (2.0 * x / o.width - 1.0) / s, v = (2.0 * y / o.height - 1.0) / s;
      if (u * u + v * v <= 1.0) m.at<unsigned char>(y, x) = 255;
    }
  const auto path = dir / "mask.png";
  cv::imwrite(path.string(), m);
  return path;
}

template <typename F>
double best_of(int repeats, const F& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

double imread_all(const std::vector<std::filesystem::path>& paths, int threads) {
  std::atomic<std::size_t> bytes{0};
  for_each_index(paths.size(), threads, [&](std::size_t i, int) {
    const cv::Mat m = cv::imread(paths[i].string(), cv::IMREAD_UNCHANGED);
    if (m.empty()) fail("{}: imread failed", paths[i].string());
    bytes += m.total();
  });
  return static_cast<double>(bytes.load());
}

// The stack stage's path before issue 16: one image at a time, read_image + pow + set_image.
void former_stack(const std::vector<std::filesystem::path>& paths, const std::filesystem::path& mask,
                  const std::filesystem::path& out, bool masked) {
  const io::ImageInfo first = io::read_image_info(paths.front());
  std::vector<std::uint32_t> index;
  if (masked) {
    index = artifacts::object_pixels(
        stages::object_mask_from_image(io::read_image(mask), first.width, first.height,
                                       mask.string()),
        mask.string());
  }
  artifacts::Stack stack = artifacts::Stack::in_memory(static_cast<int>(paths.size()), first.width,
                                                       first.height, io::DType::f32, index);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    Image img = io::read_image(paths[i]);
    stages::linearise_gamma(img, 2.2);
    stack.set_image(static_cast<int>(i), img);
  }
  artifacts::write_stack(out / "stack.rla", stack);
}

void stage_stack(const std::vector<std::filesystem::path>& paths, const std::filesystem::path& mask,
                 const std::filesystem::path& out, bool masked, const std::string& precision,
                 ProgressBar& bar) {
  stages::StageIO io;
  // The stage reports through its context, as under the executor.
  io.progress = [&bar](double f, const std::string& what) { bar.update(0.5 + 0.1 * f, what); };
  io.params = {{"precision", precision}, {"linearise", "auto"}, {"gamma", 2.2}, {"image_scale", 1}};
  io.inputs["images"] = paths;
  if (masked) io.inputs["mask"] = {mask};
  io.output_dir = out;
  stages::run_stack(io);
}

/// True when the two arrays hold the same values, bit for bit, whatever their precisions.
bool same_values(const std::filesystem::path& a, const std::filesystem::path& b) {
  const io::MappedArray x(a), y(b);
  if (x.header().shape != y.header().shape) return false;
  constexpr std::size_t kChunk = 1 << 20;
  std::vector<float> u(kChunk), v(kChunk);
  for (std::uint64_t at = 0; at < x.element_count(); at += kChunk) {
    const auto n =
        static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, x.element_count() - at));
    x.read_floats(at, n, u.data());
    y.read_floats(at, n, v.data());
    if (std::memcmp(u.data(), v.data(), n * sizeof(float)) != 0) return false;
  }
  return true;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

int stack_bench(const BenchArgs& args) {
  StackBenchOptions o;
  o.work = (std::filesystem::temp_directory_path() / "relight-bench-stack").string();
  CLI::App app{"bench stack: building a stack from 8-bit PNGs vs OpenCV's imread of the same files"};
  app.add_option("--lights", o.lights, "pictures (one per light)")->check(CLI::Range(2, 4096));
  app.add_option("--size", o.width, "picture width (height = width * 864 / 1312)")
      ->check(CLI::Range(16, 8192));
  app.add_option("--repeats", o.repeats, "timing repeats (best of)")->check(CLI::Range(1, 100));
  app.add_option("--threads", o.threads, "decoding threads (0 = every core)")
      ->check(CLI::Range(0, 256));
  app.add_option("--object", o.object, "fraction of the picture in the object mask (0 = none)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--work", o.work, "scratch folder for the pictures and stacks");
  if (const int rc = parse_bench_args(app, args); rc >= 0) return rc;
  o.height = std::max(8, o.width * 864 / 1312);
  const int threads = worker_threads(o.threads, static_cast<std::size_t>(o.lights));
  const std::filesystem::path work(o.work);
  std::filesystem::remove_all(work);
  fmt::print("bench stack: {} PNG pictures of {}x{} (8-bit RGB), object mask {:.0f}%, {} threads\n",
             o.lights, o.width, o.height, 100 * o.object, threads);
  const auto bar = progress_bar(args, "bench stack");
  const auto t_write = Clock::now();
  bar->update(0.0, "writing the pictures");
  const auto paths = write_pictures(o, work / "pictures");
  const bool masked = o.object > 0;
  const auto mask = masked ? write_mask(o, work) : std::filesystem::path();
  std::uintmax_t png_bytes = 0;
  for (const auto& p : paths) png_bytes += std::filesystem::file_size(p);
  fmt::print("  pictures written in {:.1f} s, {:.1f} MB of PNG\n", seconds_since(t_write),
             static_cast<double>(png_bytes) / 1e6);
  const auto out_stage = work / "stage", out_codes = work / "codes", out_former = work / "former";
  std::filesystem::create_directories(out_stage);
  std::filesystem::create_directories(out_codes);
  std::filesystem::create_directories(out_former);
  bar->update(0.2, "cv::imread, 1 thread");
  const double t_imread1 = best_of(o.repeats, [&] { imread_all(paths, 1); });
  bar->update(0.35, "cv::imread, threads");
  const double t_imread = best_of(o.repeats, [&] { imread_all(paths, threads); });
  bar->update(0.5, "stack stage");
  const double t_stage = best_of(o.repeats, [&] {
    std::filesystem::remove(out_stage / "stack.rla");
    stage_stack(paths, mask, out_stage, masked, "f32", *bar);
  });
  bar->update(0.6, "stack stage, codes");
  const double t_codes = best_of(o.repeats, [&] {
    std::filesystem::remove(out_codes / "stack.rla");
    stage_stack(paths, mask, out_codes, masked, "auto", *bar);
  });
  bar->update(0.65, "former stack path");
  const double t_former = best_of(o.repeats, [&] { former_stack(paths, mask, out_former, masked); });
  bar->finish();
  const bool equal = same_values(out_stage / "stack.rla", out_former / "stack.rla");
  const bool codes_equal = same_values(out_codes / "stack.rla", out_former / "stack.rla");
  const double n = o.lights;
  fmt::print("\n{:<52} {:>9} {:>9} {:>10}\n", "path", "seconds", "images/s", "vs imread");
  auto row = [&](const std::string& what, double t) {
    fmt::print("{:<52} {:>9.3f} {:>9.1f} {:>9.2f}x\n", what, t, n / t, t / t_imread);
  };
  row("cv::imread, 1 thread", t_imread1);
  row(fmt::format("cv::imread, {} threads", threads), t_imread);
  row("stack stage, f32 (table, threads, mapped stack.rla)", t_stage);
  row("stack stage, auto: u8 codes + table (the default)", t_codes);
  row("former stack path (read_image, pow, set_image)", t_former);
  fmt::print(
      "\nstack.rla {:.1f} MB in f32, {:.1f} MB as u8 codes; the values of both {} the former "
      "path's, bit for bit; peak RSS {:.0f} MB\n",
      static_cast<double>(std::filesystem::file_size(out_stage / "stack.rla")) / 1e6,
      static_cast<double>(std::filesystem::file_size(out_codes / "stack.rla")) / 1e6,
      equal && codes_equal ? "equal" : "DO NOT EQUAL", peak_rss_mb());
  std::filesystem::remove_all(work);
  return equal && codes_equal ? 0 : 1;
}

}  // namespace relight::bench
