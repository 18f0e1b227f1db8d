// `relight-pipeline bench hdr`: our response calibration (math::calibrate_camera_response:
// stratified samples, three solvers, held-out choice) and merge (stages::merge_hdr) against
// OpenCV's CalibrateDebevec + MergeDebevec and CalibrateRobertson + MergeRobertson and
// pfstools' pfshdrcalibrate, all in the same run:
//  (a) accuracy: synthetic brackets rendered from a known radiance map through three cameras
//      (a gamma-2.2 camera, a film-like S-curve in log exposure, a camera curve with toe and
//      shoulder and per-channel gammas), with shot and read noise, 8-bit quantisation and
//      clipping, 1 and 2 stops apart: error against the truth in stops;
//  (b) speed: a large set (default 3000 x 2000 = 6 MP, 4 brackets): our merge against
//      MergeDebevec with the same response, and the calibrate + merge pairs;
//  (c) Debevec's Memorial Church sequence (../shared/data/brackets/memorial_debevec, skipped
//      when absent): each method's agreement with the others (no truth exists).
// Calibrated responses are known only up to a scale, so every result is compared after the
// one scale that best fits (median ratio); errors are |log2(estimate / truth)| (stops).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "base/parallel.h"
#include "bench/bench.h"
#include "bench/hdr_peers.h"
#include "io/image_io.h"
#include "manifest/capture.h"
#include "math/response_calibrate.h"
#include "stages/hdr_merge.h"

namespace relight::bench {
namespace {

using Clock = std::chrono::steady_clock;
using hdr::LogError;
using hdr::Result;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct HdrBenchOptions {
  int width = 384;  // accuracy scenes: width x width / 2
  int brackets = 5;
  int speed_width = 3000, speed_height = 2000, speed_brackets = 4;
  int repeats = 3;
  double noise = 1.0;  // scale of the shot and read noise
  double noise_power = stages::HdrMergeOptions{}.noise_power;  // our merge weights' noise power
  double exposure_power = stages::HdrMergeOptions{}.exposure_power;
  std::string domain = "linear";
  std::string data, work, only;
  bool pfstools = true, speed = true, accuracy = true, slow_peers = false, detail = false;
};

// The synthetic cameras: code in [0, 1] from linear exposure X in [0, 1] (clipped above).
enum class Camera { gamma22, film, toe_shoulder };
const char* camera_name(Camera c) {
  return c == Camera::gamma22 ? "camera, gamma 2.2"
         : c == Camera::film  ? "film, S-curve in log exposure"
                              : "camera, toe + shoulder, RGB gammas 2.0/2.2/2.4";
}

double camera_code(Camera cam, double x, int c) {
  x = std::clamp(x, 0.0, 1.0);
  switch (cam) {
    case Camera::gamma22:
      return std::pow(x, 1 / 2.2);
    case Camera::film: {
      // Density rises as a logistic in log2 exposure, centred 4 stops below clipping.
      if (x <= 0.0) return 0.0;
      const double e = std::log2(x), lo = 1 / (1 + std::exp(0.9 * 10.0));
      return (1 / (1 + std::exp(-0.9 * (e + 4.0))) - lo) / (1 / (1 + std::exp(-3.6)) - lo);
    }
    case Camera::toe_shoulder: {
      const double v = std::pow(x, 1 / (2.0 + 0.2 * c));
      return 0.7 * v + 0.3 * (3 * v * v - 2 * v * v * v);
    }
  }
  return x;
}

// X for code z by bisection (the truth's inverse response), floored at 1e-6.
double camera_inverse(Camera cam, double z, int c) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (camera_code(cam, mid, c) < z ? lo : hi) = mid;
  }
  return std::max(0.5 * (lo + hi), 1e-6);
}

// A radiance map spanning 1e-3 .. 1e3 across x, textured and with sharp-edged blocks.
Image scene(int w, int h) {
  Image truth(w, h, 3);
  parallel_for(static_cast<std::size_t>(h), 8, [&](std::size_t y0, std::size_t y1) {
    for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y)
      for (int x = 0; x < w; ++x) {
        const double base = std::pow(10.0, -3.0 + 6.0 * x / (w - 1.0));
        const double tex = 1.0 + 0.3 * std::sin(0.3 * y) * std::cos(0.2 * x);
        const double block = ((x * 12 / w + y * 6 / h) % 3 == 0) ? 2.0 : 1.0;
        for (int c = 0; c < 3; ++c)
          truth.at(x, y, c) = static_cast<float>(base * tex * block * (0.7 + 0.15 * c));
      }
  });
  return truth;
}

std::vector<double> exposure_times(int n, double stops) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(std::pow(2.0, stops * (k - (n - 1) / 2.0)) / 30.0);
  return t;
}

// 8-bit brackets of `truth` through `cam`, with shot noise (variance a X) and read noise.
std::vector<Image> render_brackets(const Image& truth, const std::vector<double>& times,
                                   Camera cam, double noise) {
  std::vector<Image> images;
  for (std::size_t k = 0; k < times.size(); ++k) {
    Image b(truth.width, truth.height, 3);
    const std::size_t rows = static_cast<std::size_t>(truth.height);
    parallel_for(rows, 8, [&](std::size_t y0, std::size_t y1) {
      std::mt19937_64 rng(1000003 * k + y0);
      std::normal_distribution<double> n01(0.0, 1.0);
      for (std::size_t i = y0 * truth.width * 3; i < y1 * truth.width * 3; ++i) {
        const double x = truth.data[i] * times[k] * 3.0;
        const double sd = noise * std::sqrt(2e-5 * std::min(x, 1.0) + 1e-7);
        const double z = camera_code(cam, x + sd * n01(rng), static_cast<int>(i % 3));
        b.data[i] = static_cast<float>(std::clamp(std::round(255.0 * z), 0.0, 255.0) / 255.0);
      }
    });
    images.push_back(std::move(b));
  }
  return images;
}

// Pixels some bracket exposes well in every channel.
std::vector<char> recoverable(const std::vector<Image>& images) {
  std::vector<char> use(images[0].pixel_count(), 0);
  for (std::size_t p = 0; p < use.size(); ++p) {
    bool all = true;
    for (int c = 0; c < 3; ++c) {
      bool ok = false;
      for (const auto& b : images) {
        const float z = b.data[p * 3 + c];
        ok = ok || (z > 10 / 255.0f && z < 245 / 255.0f);
      }
      all = all && ok;
    }
    use[p] = all;
  }
  return use;
}

// The truth's inverse response at the 256 codes, as our table and as OpenCV's linear values.
math::CameraResponse true_response(Camera cam, std::vector<std::vector<double>>* linear) {
  math::CameraResponse known;
  known.curve = math::ResponseCurve::table;
  if (linear) linear->assign(3, std::vector<double>(256));
  for (int c = 0; c < 3; ++c)
    for (int z = 0; z < 256; ++z) {
      const double x = camera_inverse(cam, z / 255.0, c);
      if (linear) (*linear)[static_cast<std::size_t>(c)][static_cast<std::size_t>(z)] = x;
      known.log_table[static_cast<std::size_t>(c)].push_back(std::log(x));
    }
  return known;
}

// Pixels of `use` whose brightest unclipped green code (over the brackets) lies in [lo, hi).
std::vector<char> band(const std::vector<Image>& images, const std::vector<char>& use, int lo,
                       int hi) {
  std::vector<char> out(use.size(), 0);
  for (std::size_t p = 0; p < use.size(); ++p) {
    if (!use[p]) continue;
    int best = -1;
    for (const auto& b : images) {
      const int z = static_cast<int>(std::lround(b.data[p * 3 + 1] * 255.0f));
      if (z < 245) best = std::max(best, z);
    }
    out[p] = best >= lo && best < hi;
  }
  return out;
}

Result ours(const std::vector<Image>& images, const std::vector<double>& times,
            const math::CameraResponse* known, int repeats,
            const std::optional<std::array<float, 3>>& invalid = std::nullopt,
            double noise_power = stages::HdrMergeOptions{}.noise_power,
            double exposure_power = stages::HdrMergeOptions{}.exposure_power,
            stages::HdrDomain domain = stages::HdrMergeOptions{}.domain) {
  Result r{known ? "ours merge, same response" : "ours calibrate+merge", {}, 0, true, ""};
  std::vector<stages::HdrBracket> br;
  math::BracketSet set;
  for (std::size_t k = 0; k < images.size(); ++k) {
    br.push_back({&images[k], times[k]});
    set.images.push_back(&images[k]);
    set.exposures.push_back(times[k]);
  }
  double best = 1e300;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto t0 = Clock::now();
    stages::HdrMergeOptions opt;
    opt.invalid_colour = invalid;
    opt.noise_power = noise_power;
    opt.exposure_power = exposure_power;
    opt.domain = domain;
    if (known) {
      opt.response = *known;
    } else {
      math::CalibrateOptions co;
      co.invalid_colour = invalid;
      const math::Calibration cal = math::calibrate_camera_response({&set, 1}, co);
      opt.response = cal.response;
      r.note = cal.solver + (cal.degree ? fmt::format(" (degree {})", cal.degree) : "");
    }
    r.radiance = stages::merge_hdr(br, opt).radiance;
    best = std::min(best, seconds_since(t0));
  }
  r.seconds = best;
  return r;
}

std::vector<std::filesystem::path> write_brackets(const std::vector<Image>& images,
                                                  const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> files;
  for (std::size_t k = 0; k < images.size(); ++k) {
    files.push_back(dir / fmt::format("bracket_{}.png", k));
    io::write_image(files.back(), images[k], {io::ExrPixelType::float32, 8});
  }
  return files;
}

std::string cell(const Result& r, const LogError& e) {
  return r.ok ? fmt::format("{:.3f} / {:.3f}", e.median, e.p95) : std::string("-");
}

void accuracy_part(const HdrBenchOptions& o) {
  const int w = o.width, h = o.width / 2;
  const Image truth = scene(w, h);
  std::printf(
      "accuracy: %dx%d, %d brackets, shot + read noise x%.2g, 8-bit; median / p95 error vs "
      "truth in stops over the pixels some bracket exposes well\n",
      w, h, o.brackets, o.noise);
  std::printf("  %-48s %5s  %-15s %-15s %-15s %-15s %-15s %s\n", "camera", "stops", "ours",
              "OpenCV Deb.", "OpenCV Rob.", "pfstools", "ours, true resp", "our solver");
  for (Camera cam : {Camera::gamma22, Camera::film, Camera::toe_shoulder})
    for (double stops : {1.0, 2.0}) {
      const std::vector<double> times = exposure_times(o.brackets, stops);
      const std::vector<Image> images = render_brackets(truth, times, cam, o.noise);
      const std::vector<char> use = recoverable(images);
      const stages::HdrDomain dom =
          o.domain == "linear" ? stages::HdrDomain::linear : stages::HdrDomain::log;
      const Result a =
          ours(images, times, nullptr, 1, std::nullopt, o.noise_power, o.exposure_power, dom);
      const Result b = hdr::opencv_debevec(images, times, nullptr, 1);
      const Result c = hdr::opencv_robertson(images, times, 1);
      Result d{"pfstools", {}, 0, false, ""};
      if (o.pfstools) {
        const auto dir = std::filesystem::path(o.work) / fmt::format("acc_{}_{}", int(cam), stops);
        d = hdr::pfstools(write_brackets(images, dir), times, dir);
      }
      auto err = [&](const Result& r) {
        return r.ok ? hdr::log_error(r.radiance, truth, use) : LogError{};
      };
      const math::CameraResponse known = true_response(cam, nullptr);
      const Result t =
          ours(images, times, &known, 1, std::nullopt, o.noise_power, o.exposure_power, dom);
      std::printf("  %-48s %5.0f  %-15s %-15s %-15s %-15s %-15s %s\n", camera_name(cam), stops,
                  cell(a, err(a)).c_str(), cell(b, err(b)).c_str(), cell(c, err(c)).c_str(),
                  cell(d, err(d)).c_str(), cell(t, err(t)).c_str(), a.note.c_str());
      if (o.detail) {
        // Where the errors are: by the pixel's brightest unclipped green code.
        const int edges[] = {0, 32, 64, 128, 192, 245};
        for (int i = 0; i + 1 < 6; ++i) {
          const std::vector<char> u = band(images, use, edges[i], edges[i + 1]);
          const auto n = std::count(u.begin(), u.end(), 1);
          auto e = [&](const Result& r) {
            return r.ok ? cell(r, hdr::log_error(r.radiance, truth, u)) : std::string("-");
          };
          std::printf("    best code %3d..%3d (%5.1f%%)%20s %-15s %-15s %-15s %-15s %-15s\n",
                      edges[i], edges[i + 1] - 1,
                      100.0 * static_cast<double>(n) / static_cast<double>(std::max<std::ptrdiff_t>(
                                                           1, std::count(use.begin(), use.end(), 1))),
                      "", e(a).c_str(), e(b).c_str(), e(c).c_str(), e(d).c_str(), e(t).c_str());
        }
      }
    }
}

void speed_row(const Result& r, const Image* truth, const std::vector<char>* use, double ref) {
  if (!r.ok) {
    std::printf("  %-44s %s\n", r.method.c_str(), r.note.c_str());
    return;
  }
  const LogError e = truth ? hdr::log_error(r.radiance, *truth, *use) : LogError{};
  std::printf("  %-44s %9.1f %8.2fx %8.3f\n", r.method.c_str(), r.seconds * 1e3, r.seconds / ref,
              e.median);
}

void speed_part(const HdrBenchOptions& o) {
  const int w = o.speed_width, h = o.speed_height;
  const Image truth = scene(w, h);
  const Camera cam = Camera::toe_shoulder;
  const std::vector<double> times = exposure_times(o.speed_brackets, 2.0);
  const std::vector<Image> images = render_brackets(truth, times, cam, o.noise);
  // The same response for both merges: the truth's inverse at the 256 codes.
  std::vector<std::vector<double>> known_linear;
  const math::CameraResponse known = true_response(cam, &known_linear);
  const double output_mb = static_cast<double>(truth.pixel_count()) * 5 * 4 / 1e6;
  std::printf(
      "\nspeed: %dx%d (%.1f MP), %d brackets 2 stops apart, %s; best of %d; the merge's "
      "output images %.0f MB, its working buffers %.0f MB more\n",
      w, h, static_cast<double>(truth.pixel_count()) / 1e6, o.speed_brackets, camera_name(cam),
      o.repeats, output_mb, static_cast<double>(truth.pixel_count()) * 13 / 1e6);
  if (!o.only.empty()) {
    const Result r = o.only == "ours" ? ours(images, times, &known, o.repeats)
                                      : hdr::opencv_debevec(images, times, &known_linear, o.repeats);
    speed_row(r, nullptr, nullptr, r.seconds);
    return;
  }
  const std::vector<char> use = recoverable(images);
  std::printf("  %-44s %9s %9s %8s\n", "method", "ms", "vs ours", "median");
  const Result a = ours(images, times, &known, o.repeats);
  speed_row(a, &truth, &use, a.seconds);
  speed_row(hdr::opencv_debevec(images, times, &known_linear, o.repeats), &truth, &use, a.seconds);
  const Result b = ours(images, times, nullptr, 1);
  speed_row(b, &truth, &use, b.seconds);
  speed_row(hdr::opencv_debevec(images, times, nullptr, 1), &truth, &use, b.seconds);
  if (!o.slow_peers) {
    std::printf("  (OpenCV's Robertson pair and pfstools: --slow-peers; minutes at this size)\n");
    return;
  }
  speed_row(hdr::opencv_robertson(images, times, 1), &truth, &use, b.seconds);
  if (o.pfstools) {
    const auto dir = std::filesystem::path(o.work) / "speed";
    speed_row(hdr::pfstools(write_brackets(images, dir), times, dir), &truth, &use, b.seconds);
  }
}

void memorial_part(const HdrBenchOptions& o) {
  const std::filesystem::path dir = o.data;
  if (!std::filesystem::exists(dir / "shutter_times.txt")) {
    std::printf("\nmemorial: skipped (%s is absent)\n", dir.string().c_str());
    return;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<double> times;
  std::istringstream in(read_file_text(dir / "shutter_times.txt"));
  for (std::string line; in >> line;) times.push_back(manifest::parse_shutter(line));
  if (times.size() != files.size())
    fail("{}: {} shutter times for {} images", (dir / "shutter_times.txt").string(), times.size(),
         files.size());
  std::vector<Image> images;
  for (const auto& f : files) images.push_back(io::read_image(f));
  // Debevec's pure-blue border is left out of our calibration and every comparison.
  std::vector<char> valid(images[0].pixel_count(), 1);
  for (const auto& b : images)
    for (std::size_t p = 0; p < b.pixel_count(); ++p)
      if (b.data[p * 3] == 0.0f && b.data[p * 3 + 1] == 0.0f && b.data[p * 3 + 2] == 1.0f)
        valid[p] = 0;
  std::printf(
      "\nmemorial (%s): %zu brackets %dx%d; no truth: median disagreement in stops between "
      "methods over the %zu pixels outside the blue border\n",
      dir.string().c_str(), files.size(), images[0].width, images[0].height,
      static_cast<std::size_t>(std::count(valid.begin(), valid.end(), 1)));
  std::vector<Result> rs;
  rs.push_back(ours(images, times, nullptr, 1, std::array<float, 3>{0.0f, 0.0f, 1.0f}));
  rs.push_back(hdr::opencv_debevec(images, times, nullptr, 1));
  rs.push_back(hdr::opencv_robertson(images, times, 1));
  if (o.pfstools) rs.push_back(hdr::pfstools(files, times, std::filesystem::path(o.work) / "memorial"));
  std::printf("  %-42s", "method");
  for (const Result& r : rs) std::printf(" %12.12s", r.method.c_str());
  std::printf(" %9s\n", "ms");
  for (const Result& a : rs) {
    std::printf("  %-42s", (a.method + (a.note.empty() ? "" : " [" + a.note + "]")).c_str());
    for (const Result& b : rs)
      std::printf(" %12s", a.ok && b.ok ? fmt::format("{:.3f}", hdr::log_error(a.radiance,
                                                                               b.radiance, valid)
                                                                     .median)
                                              .c_str()
                                        : "-");
    std::printf(" %9.1f\n", a.seconds * 1e3);
  }
}

}  // namespace

int hdr_bench(const BenchArgs& args) {
  HdrBenchOptions o;
  o.data = std::string(RELIGHT_SOURCE_DIR) + "/../shared/data/brackets/memorial_debevec";
  o.work = (std::filesystem::temp_directory_path() / "relight-bench-hdr").string();
  CLI::App app{"bench hdr: our response calibration and HDR merge vs OpenCV (Debevec, Robertson) "
               "and pfstools"};
  app.add_option("--size", o.width, "accuracy scenes' width (height = width / 2)")
      ->check(CLI::Range(16, 8192));
  app.add_option("--brackets", o.brackets, "accuracy scenes' brackets")->check(CLI::Range(2, 16));
  app.add_option("--speed-width", o.speed_width, "speed scene width")->check(CLI::Range(16, 20000));
  app.add_option("--speed-height", o.speed_height, "speed scene height")
      ->check(CLI::Range(16, 20000));
  app.add_option("--speed-brackets", o.speed_brackets, "speed scene brackets, 2 stops apart")
      ->check(CLI::Range(2, 16));
  app.add_option("--repeats", o.repeats, "timing repeats (best of)")->check(CLI::Range(1, 100));
  app.add_option("--noise", o.noise, "scale of the camera noise")->check(CLI::Range(0.0, 50.0));
  app.add_option("--exposure-power", o.exposure_power,
                 "accuracy: our merge weights' exposure power, (t / t_max)^q")
      ->check(CLI::Range(0.0, 8.0));
  app.add_option("--domain", o.domain, "accuracy: our merge's domain")
      ->check(CLI::IsMember({"log", "linear"}));
  app.add_option("--noise-power", o.noise_power,
                 "accuracy: our merge weights' noise power (0: the hat weight alone)")
      ->check(CLI::Range(0.0, 8.0));
  app.add_option("--data", o.data, "folder of the Memorial Church brackets");
  app.add_option("--work", o.work, "scratch folder for pfstools files");
  app.add_option("--only", o.only,
                 "speed part only, one merge (for /usr/bin/time -v): ours | opencv")
      ->check(CLI::IsMember({"ours", "opencv"}));
  app.add_flag("!--no-pfstools", o.pfstools, "skip pfstools");
  app.add_flag("!--no-speed", o.speed, "skip the large speed scene");
  app.add_flag("--slow-peers", o.slow_peers,
               "time OpenCV's Robertson pair and pfstools on the large scene too");
  app.add_flag("!--no-accuracy", o.accuracy, "skip the accuracy scenes and Memorial");
  app.add_flag("--detail", o.detail,
               "accuracy errors by the pixel's brightest unclipped code (where the tail is)");
  if (const int rc = parse_bench_args(app, args); rc >= 0) return rc;
  if (!o.only.empty()) {
    speed_part(o);
    return 0;
  }
  if (o.accuracy) accuracy_part(o);
  if (o.speed) speed_part(o);
  if (o.accuracy) memorial_part(o);
  return 0;
}

}  // namespace relight::bench
