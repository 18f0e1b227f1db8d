// `relight-pipeline bench hdr`: our HDR merge (stages::merge_hdr, eq. 2.1, with our own
// Debevec-Malik calibration) against OpenCV's MergeDebevec (+ CalibrateDebevec) and pfstools'
// pfsinhdrgen | pfshdrcalibrate, on
//  (a) synthetic brackets rendered from a known radiance map through a gamma-2.2 camera with
//      8-bit quantisation, noise and clipping: error against the truth, and
//  (b) Debevec's Memorial Church sequence (../shared/data/brackets/memorial_debevec, skipped
//      when absent): agreement with OpenCV where no truth exists,
// with the time of each and its ratio to ours. Calibrated responses are known only up to a
// scale, so every result is compared after the one scale that best fits (median ratio), and
// errors are |log2(estimate / truth)|, i.e. in stops. OpenCV 4.6's triangle weight is never
// zero at codes 0 and 255, so clipped samples leak into its result: the table separates the
// pixels where some (not all) brackets are clipped.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "bench/bench.h"
#include "io/image_io.h"
#include "manifest/capture.h"
#include "stages/hdr_merge.h"

namespace relight::bench {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct HdrBenchOptions {
  int width = 256;
  int height = 128;
  int brackets = 7;
  int repeats = 3;
  int samples = 200;
  double lambda = 50.0;
  double noise = 0.5;  // camera noise, 8-bit codes (standard deviation)
  std::string data;
  bool pfstools = true;
  std::string work;
};

// Our RGB float [0, 1] picture as OpenCV's 8-bit BGR (confined to this file).
cv::Mat bgr8_from_image(const Image& im) {
  cv::Mat m(im.height, im.width, CV_8UC3);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const float* p = im.pixel(x, y);
      auto code = [](float v) {
        return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
      };
      m.at<cv::Vec3b>(y, x) = {code(p[2]), code(p[1]), code(p[0])};
    }
  return m;
}

Image image_from_bgr32(const cv::Mat& m) {
  Image im(m.cols, m.rows, 3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const cv::Vec3f v = m.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = std::isfinite(v[2 - c]) ? v[2 - c] : -1.0f;
    }
  return im;
}

// Median of |log2(s a / b)| and its 95th percentile over `use`, with s the median of b / a.
struct LogError {
  double median = 0, p95 = 0;
  std::size_t pixels = 0, nonfinite = 0;
};

LogError log_error(const Image& est, const Image& ref, const std::vector<char>& use) {
  std::vector<double> ratios;
  LogError e;
  for (std::size_t p = 0; p < est.pixel_count(); ++p) {
    if (!use[p]) continue;
    for (int c = 0; c < 3; ++c) {
      const double a = est.data[p * 3 + c], b = ref.data[p * 3 + c];
      if (!(a > 0) || !(b > 0) || !std::isfinite(a)) {
        ++e.nonfinite;
        continue;
      }
      ratios.push_back(std::log2(b / a));
    }
  }
  if (ratios.empty()) return e;
  std::vector<double> sorted = ratios;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double shift = sorted[sorted.size() / 2];
  for (double& r : ratios) r = std::abs(r - shift);
  std::sort(ratios.begin(), ratios.end());
  e.median = ratios[ratios.size() / 2];
  e.p95 = ratios[std::min(ratios.size() - 1, ratios.size() * 95 / 100)];
  e.pixels = ratios.size();
  return e;
}

struct Result {
  std::string method;
  Image radiance;
  double seconds = 0;
  bool ok = true;
  std::string note;
};

Result run_ours(const std::vector<Image>& images, const std::vector<double>& times,
                const stages::HdrMergeOptions& base, bool calibrate, const HdrBenchOptions& o) {
  Result r{calibrate ? "ours: calibrate + merge" : "ours: known response", {}, 0, true, ""};
  std::vector<stages::HdrBracket> br;
  for (std::size_t k = 0; k < images.size(); ++k) br.push_back({&images[k], times[k]});
  double best = 1e300;
  for (int rep = 0; rep < o.repeats; ++rep) {
    const auto t0 = Clock::now();
    stages::HdrMergeOptions opt = base;
    if (calibrate) opt.response = stages::calibrate_response(br, opt, o.samples, o.lambda, 1);
    r.radiance = stages::merge_hdr(br, opt).radiance;
    best = std::min(best, seconds_since(t0));
  }
  r.seconds = best;
  return r;
}

Result run_opencv(const std::vector<Image>& images, const std::vector<double>& times,
                  const cv::Mat* known_response, const HdrBenchOptions& o) {
  Result r{known_response ? "OpenCV MergeDebevec: known response"
                          : "OpenCV CalibrateDebevec + MergeDebevec",
           {},
           0,
           true,
           ""};
  std::vector<cv::Mat> mats;
  for (const auto& im : images) mats.push_back(bgr8_from_image(im));
  std::vector<float> t(times.begin(), times.end());
  double best = 1e300;
  for (int rep = 0; rep < o.repeats; ++rep) {
    const auto t0 = Clock::now();
    cv::Mat response, hdr;
    if (known_response) {
      response = *known_response;
    } else {
      cv::createCalibrateDebevec(o.samples, static_cast<float>(o.lambda))
          ->process(mats, response, t);
    }
    cv::createMergeDebevec()->process(mats, hdr, t, response);
    best = std::min(best, seconds_since(t0));
    r.radiance = image_from_bgr32(hdr);
  }
  r.seconds = best;
  return r;
}

Result run_pfstools(const std::vector<std::filesystem::path>& files,
                    const std::vector<double>& times, const HdrBenchOptions& o,
                    const std::string& tag) {
  Result r{"pfstools pfsinhdrgen | pfshdrcalibrate", {}, 0, true, ""};
  if (!o.pfstools || std::system("command -v pfshdrcalibrate > /dev/null 2>&1") != 0) {
    r.ok = false;
    r.note = "skipped: pfstools not installed";
    return r;
  }
  const std::filesystem::path dir = std::filesystem::path(o.work) / tag;
  std::filesystem::create_directories(dir);
  std::string script;
  for (std::size_t k = 0; k < files.size(); ++k)
    script += fmt::format("{} {} 8 100 0\n", std::filesystem::absolute(files[k]).string(),
                          1.0 / times[k]);
  write_file_atomic(dir / "brackets.hdrgen", script);
  const std::string cmd = fmt::format(
      "pfsinhdrgen '{0}/brackets.hdrgen' | pfshdrcalibrate 2> '{0}/pfs.log' | pfsoutpfm "
      "'{0}/out.pfm'",
      dir.string());
  const auto t0 = Clock::now();
  const int rc = std::system(cmd.c_str());
  r.seconds = seconds_since(t0);
  if (rc != 0 || !std::filesystem::exists(dir / "out.pfm")) {
    r.ok = false;
    r.note = fmt::format("failed (exit {}); see {}/pfs.log", rc, dir.string());
    return r;
  }
  r.radiance = io::read_image(dir / "out.pfm");
  return r;
}

void print_row(const Result& r, const LogError& all, const LogError* part, double ours_s) {
  if (!r.ok) {
    std::printf("  %-42s %s\n", r.method.c_str(), r.note.c_str());
    return;
  }
  std::string part_s =
      part ? fmt::format("{:>7.3f} {:>7.3f}", part->median, part->p95) : std::string(15, ' ');
  std::printf("  %-42s %7.3f %7.3f   %s %9zu %9.1f %7.2fx\n", r.method.c_str(), all.median, all.p95,
              part_s.c_str(), all.nonfinite, r.seconds * 1e3, r.seconds / ours_s);
}

void print_header(const char* what) {
  std::printf("  %-42s %7s %7s   %7s %7s %9s %9s %8s\n", "method", what, "p95", "clip.med", "p95",
              "bad", "ms", "vs ours");
}

int synthetic_part(const HdrBenchOptions& o) {
  // A radiance map spanning 1e-3 .. 1e3 (log-uniform across x, textured in y) with a patch
  // beyond every bracket's range (1e6) and one below it (1e-6).
  const int w = o.width, h = o.height;
  Image truth(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double base = std::pow(10.0, -3.0 + 6.0 * x / (w - 1.0));
      const double tex = 1.0 + 0.3 * std::sin(0.3 * y) * std::cos(0.2 * x);
      for (int c = 0; c < 3; ++c)
        truth.at(x, y, c) = static_cast<float>(base * tex * (0.7 + 0.15 * c));
    }
  for (int y = 0; y < h / 8; ++y)
    for (int x = 0; x < w / 8; ++x)
      for (int c = 0; c < 3; ++c) {
        truth.at(x, y, c) = 1e-6f;
        truth.at(w - 1 - x, y, c) = 1e6f;
      }
  std::vector<double> times;
  for (int k = 0; k < o.brackets; ++k) times.push_back(std::pow(4.0, k - o.brackets / 2) / 30.0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, o.noise);
  std::vector<Image> images;
  for (double t : times) {
    Image b(w, h, 3);
    for (std::size_t i = 0; i < b.data.size(); ++i) {
      const double x = std::min(1.0, truth.data[i] * t * 3.0);
      const double code =
          std::clamp(std::round(255.0 * std::pow(x, 1 / 2.2) + noise(rng)), 0.0, 255.0);
      b.data[i] = static_cast<float>(code / 255.0);
    }
    images.push_back(std::move(b));
  }
  // Pixels some bracket exposes well (all channels), and among them those some bracket clips.
  std::vector<char> recoverable(truth.pixel_count(), 0), partly(truth.pixel_count(), 0);
  for (std::size_t p = 0; p < truth.pixel_count(); ++p) {
    bool all_ok = true, clipped = false;
    for (int c = 0; c < 3; ++c) {
      bool ok = false;
      for (const auto& b : images) {
        const float z = b.data[p * 3 + c];
        ok = ok || (z > 10 / 255.0f && z < 245 / 255.0f);
        clipped = clipped || z >= 1.0f;
      }
      all_ok = all_ok && ok;
    }
    recoverable[p] = all_ok;
    partly[p] = all_ok && clipped;
  }
  stages::HdrMergeOptions known;
  known.response = {math::ResponseCurve::gamma, 2.2, {}};
  cv::Mat known_cv(256, 1, CV_32FC3);
  for (int z = 0; z < 256; ++z) {
    const float v = static_cast<float>(std::pow(std::max(z, 1) / 255.0, 2.2));
    known_cv.at<cv::Vec3f>(z, 0) = {v, v, v};
  }
  std::vector<std::filesystem::path> files;
  const std::filesystem::path dir = std::filesystem::path(o.work) / "synthetic";
  std::filesystem::create_directories(dir);
  for (std::size_t k = 0; k < images.size(); ++k) {
    files.push_back(dir / fmt::format("bracket_{}.png", k));
    io::write_image(files.back(), images[k], {io::ExrPixelType::float32, 8});
  }
  std::printf(
      "synthetic: %dx%d, %d brackets 2 stops apart (%.4g s .. %.4g s), gamma 2.2 camera, "
      "noise %.2f codes, radiance 1e-6 .. 1e6\n",
      w, h, o.brackets, times.front(), times.back(), o.noise);
  std::printf(
      "  error vs truth in stops (|log2|, after the best global scale) over %zu well-exposed "
      "pixels; clip.: the %zu of them that some bracket clips\n",
      static_cast<std::size_t>(std::count(recoverable.begin(), recoverable.end(), 1)),
      static_cast<std::size_t>(std::count(partly.begin(), partly.end(), 1)));
  print_header("median");
  const Result ours_known = run_ours(images, times, known, false, o);
  const Result ours_cal = run_ours(images, times, known, true, o);
  const Result cv_known = run_opencv(images, times, &known_cv, o);
  const Result cv_cal = run_opencv(images, times, nullptr, o);
  const Result pfs = run_pfstools(files, times, o, "synthetic");
  for (const Result* r : {&ours_known, &cv_known, &ours_cal, &cv_cal, &pfs}) {
    if (!r->ok) {
      print_row(*r, {}, nullptr, 1);
      continue;
    }
    const LogError all = log_error(r->radiance, truth, recoverable);
    const LogError part = log_error(r->radiance, truth, partly);
    const double ref = r == &ours_known || r == &cv_known ? ours_known.seconds : ours_cal.seconds;
    print_row(*r, all, &part, ref);
  }
  return 0;
}

int memorial_part(const HdrBenchOptions& o) {
  const std::filesystem::path dir = o.data;
  if (!std::filesystem::exists(dir / "shutter_times.txt")) {
    std::printf("memorial: skipped (%s is absent)\n", dir.string().c_str());
    return 0;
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
  // Debevec's pure-blue border is excluded from our merge and from every comparison.
  std::vector<char> valid(images[0].pixel_count(), 1);
  for (const auto& b : images)
    for (std::size_t p = 0; p < b.pixel_count(); ++p)
      if (b.data[p * 3] == 0.0f && b.data[p * 3 + 1] == 0.0f && b.data[p * 3 + 2] == 1.0f)
        valid[p] = 0;
  stages::HdrMergeOptions opt;
  opt.invalid_colour = std::array<float, 3>{0.0f, 0.0f, 1.0f};
  std::printf(
      "\nmemorial (%s): %zu brackets %dx%d, %.4g s .. %.4g s; no truth: agreement with "
      "OpenCV CalibrateDebevec + MergeDebevec\n",
      dir.string().c_str(), files.size(), images[0].width, images[0].height, times.back(),
      times.front());
  std::printf("  over %zu pixels outside the blue border, in stops after the best global scale\n",
              static_cast<std::size_t>(std::count(valid.begin(), valid.end(), 1)));
  print_header("vs cv");
  const Result cv_cal = run_opencv(images, times, nullptr, o);
  const Result ours_cal = run_ours(images, times, opt, true, o);
  const Result pfs = run_pfstools(files, times, o, "memorial");
  for (const Result* r : {&ours_cal, &cv_cal, &pfs}) {
    if (!r->ok) {
      print_row(*r, {}, nullptr, 1);
      continue;
    }
    print_row(*r, log_error(r->radiance, cv_cal.radiance, valid), nullptr, ours_cal.seconds);
  }
  return 0;
}

}  // namespace

int hdr_bench(const BenchArgs& args) {
  HdrBenchOptions o;
  o.data = std::string(RELIGHT_SOURCE_DIR) + "/../shared/data/brackets/memorial_debevec";
  o.work = (std::filesystem::temp_directory_path() / "relight-bench-hdr").string();
  CLI::App app{"bench hdr: our HDR merge vs OpenCV MergeDebevec/CalibrateDebevec and pfstools"};
  app.add_option("--size", o.width, "synthetic map width (height = width / 2)")
      ->check(CLI::Range(8, 8192));
  app.add_option("--brackets", o.brackets, "synthetic brackets, 2 stops apart")
      ->check(CLI::Range(2, 16));
  app.add_option("--repeats", o.repeats, "timing repeats (best of)")->check(CLI::Range(1, 100));
  app.add_option("--samples", o.samples, "calibration pixels")->check(CLI::Range(10, 100000));
  app.add_option("--lambda", o.lambda, "Debevec-Malik smoothness")->check(CLI::Range(0.0, 1e6));
  app.add_option("--noise", o.noise, "camera noise (8-bit codes)")->check(CLI::Range(0.0, 50.0));
  app.add_option("--data", o.data, "folder of the Memorial Church brackets");
  app.add_option("--work", o.work, "scratch folder for pfstools files");
  app.add_flag("!--no-pfstools", o.pfstools, "skip pfstools");
  if (const int rc = parse_bench_args(app, args); rc >= 0) return rc;
  o.height = o.width / 2;
  synthetic_part(o);
  memorial_part(o);
  return 0;
}

}  // namespace relight::bench
