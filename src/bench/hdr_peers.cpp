#include "bench/hdr_peers.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>

#include "base/files.h"
#include "io/image_io.h"

namespace relight::bench::hdr {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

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

}  // namespace

LogError log_error(const Image& est, const Image& ref, const std::vector<char>& use) {
  // Per channel: a calibrated response is known up to one scale per channel (white balance).
  std::vector<double> ratios[3];
  LogError e;
  for (std::size_t p = 0; p < est.pixel_count(); ++p) {
    if (!use[p]) continue;
    for (int c = 0; c < 3; ++c) {
      const double a = est.data[p * 3 + c], b = ref.data[p * 3 + c];
      if (!(a > 0) || !(b > 0) || !std::isfinite(a)) {
        ++e.nonfinite;
        continue;
      }
      ratios[c].push_back(std::log2(b / a));
    }
  }
  std::vector<double> all;
  for (auto& r : ratios) {
    if (r.empty()) continue;
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(),
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double shift = sorted[sorted.size() / 2];
    for (double v : r) all.push_back(std::abs(v - shift));
  }
  if (all.empty()) return e;
  std::sort(all.begin(), all.end());
  e.median = all[all.size() / 2];
  e.p95 = all[std::min(all.size() - 1, all.size() * 95 / 100)];
  e.pixels = all.size();
  return e;
}

Result opencv_debevec(const std::vector<Image>& images, const std::vector<double>& times,
                      const std::vector<std::vector<double>>* known, int repeats) {
  Result r{known ? "OpenCV MergeDebevec, same response" : "OpenCV CalibrateDebevec+MergeDebevec",
           {}, 0, true, ""};
  std::vector<cv::Mat> mats;
  for (const auto& im : images) mats.push_back(bgr8_from_image(im));
  std::vector<float> t(times.begin(), times.end());
  cv::Mat given;
  if (known) {
    given = cv::Mat(256, 1, CV_32FC3);
    for (int z = 0; z < 256; ++z)
      given.at<cv::Vec3f>(z, 0) = {static_cast<float>((*known)[2][static_cast<std::size_t>(z)]),
                                   static_cast<float>((*known)[1][static_cast<std::size_t>(z)]),
                                   static_cast<float>((*known)[0][static_cast<std::size_t>(z)])};
  }
  double best = 1e300;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto t0 = Clock::now();
    cv::Mat response = given, out;
    if (!known) cv::createCalibrateDebevec()->process(mats, response, t);
    cv::createMergeDebevec()->process(mats, out, t, response);
    best = std::min(best, seconds_since(t0));
    r.radiance = image_from_bgr32(out);
  }
  r.seconds = best;
  return r;
}

Result opencv_robertson(const std::vector<Image>& images, const std::vector<double>& times,
                        int repeats) {
  Result r{"OpenCV CalibrateRobertson+MergeRobertson", {}, 0, true, ""};
  std::vector<cv::Mat> mats;
  for (const auto& im : images) mats.push_back(bgr8_from_image(im));
  std::vector<float> t(times.begin(), times.end());
  double best = 1e300;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto t0 = Clock::now();
    cv::Mat response, out;
    cv::createCalibrateRobertson()->process(mats, response, t);
    cv::createMergeRobertson()->process(mats, out, t, response);
    best = std::min(best, seconds_since(t0));
    r.radiance = image_from_bgr32(out);
  }
  r.seconds = best;
  return r;
}

Result pfstools(const std::vector<std::filesystem::path>& files, const std::vector<double>& times,
                const std::filesystem::path& dir) {
  Result r{"pfstools pfsinhdrgen | pfshdrcalibrate", {}, 0, true, ""};
  if (std::system("command -v pfshdrcalibrate > /dev/null 2>&1") != 0) {
    r.ok = false;
    r.note = "skipped: pfstools not installed";
    return r;
  }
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

}  // namespace relight::bench::hdr
