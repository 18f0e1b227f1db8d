#pragma once
// The peers of `bench hdr` (OpenCV's Debevec and Robertson pairs, pfstools) and the error
// measure, so src/bench/hdr.cpp holds only the scenes and the tables.
#include <filesystem>
#include <string>
#include <vector>

#include "math/image.h"

namespace relight::bench::hdr {

/// One method's result on one set of brackets.
struct Result {
  std::string method;
  Image radiance;
  double seconds = 0;  ///< best of the repeats
  bool ok = true;
  std::string note;    ///< why not ok, or what was chosen
};

/// Median and 95th percentile of |log2(s_c est / ref)| over the pixels `use` marks and the
/// channels c, after the one scale s_c per channel (median ratio) that fits best (a calibrated
/// response is known up to a scale per channel); non-positive or non-finite estimates counted.
struct LogError {
  double median = 0, p95 = 0;
  std::size_t pixels = 0, nonfinite = 0;
};
LogError log_error(const Image& est, const Image& ref, const std::vector<char>& use);

/// OpenCV CalibrateDebevec (samples, lambda) + MergeDebevec, or with `known` (256 linear
/// values per channel, RGB) MergeDebevec alone.
Result opencv_debevec(const std::vector<Image>& images, const std::vector<double>& times,
                      const std::vector<std::vector<double>>* known, int repeats);
/// OpenCV CalibrateRobertson + MergeRobertson.
Result opencv_robertson(const std::vector<Image>& images, const std::vector<double>& times,
                        int repeats);
/// pfsinhdrgen | pfshdrcalibrate (Robertson, pfstools' own) | pfsoutpfm on `files`, in `dir`.
Result pfstools(const std::vector<std::filesystem::path>& files, const std::vector<double>& times,
                const std::filesystem::path& dir);

}  // namespace relight::bench::hdr
