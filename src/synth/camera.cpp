#include "synth/camera.h"

#include <algorithm>
#include <cmath>

#include "base/parallel.h"
#include "synth/random.h"

namespace relight::synth {

const std::vector<ShutterSpeed>& shutter_ladder() {
  static const std::vector<ShutterSpeed> ladder = [] {
    std::vector<ShutterSpeed> v;
    for (int d :
         {4000, 3200, 2500, 2000, 1600, 1250, 1000, 800, 640, 500, 400, 320, 250, 200, 160, 125,
          100,  80,   60,   50,   40,   30,   25,   20,  15,  13,  10,  8,   6,   5,   4}) {
      v.push_back({"1/" + std::to_string(d), 1.0 / d});
    }
    for (const char* s : {"0.3", "0.4", "0.5", "0.6", "0.8", "1",  "1.3", "1.6", "2",  "2.5", "3.2",
                          "4",   "5",   "6",   "8",   "10",  "13", "15",  "20",  "25", "30"}) {
      v.push_back({std::string(s) + "\"", std::stod(s)});
    }
    return v;
  }();
  return ladder;
}

int nearest_shutter_index(double seconds) {
  const auto& ladder = shutter_ladder();
  int best = 0;
  double best_d = HUGE_VAL;
  const double target = std::log2(std::max(seconds, 1e-30));
  for (std::size_t i = 0; i < ladder.size(); ++i) {
    const double d = std::abs(std::log2(ladder[i].seconds) - target);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

double exposure_gain(const ExposureSettings& s) {
  return s.shutter * (s.iso / 100.0) * (8.0 / s.aperture) * (8.0 / s.aperture);
}

int program_shutter_index(const Image& radiance, const ExposureSettings& settings, double target) {
  double sum = 0.0;
  for (float v : radiance.data) sum += v;
  const double mean = radiance.data.empty() ? 0.0 : sum / radiance.data.size();
  ExposureSettings unit = settings;
  unit.shutter = 1.0;
  const double gain_per_second = exposure_gain(unit);
  if (!(mean > 0.0)) return static_cast<int>(shutter_ladder().size()) - 1;
  return nearest_shutter_index(target / (mean * gain_per_second));
}

double linear_from_code(double code, Encoding encoding) {
  code = std::clamp(code, 0.0, 1.0);
  if (encoding == Encoding::gamma22) return std::pow(code, 2.2);
  return code <= 0.04045 ? code / 12.92 : std::pow((code + 0.055) / 1.055, 2.4);
}

namespace {

/// Sensor values of `radiance` with noise, clipped to [0, 1], passed to `store(q, s)`.
template <typename Store>
void expose(const Image& radiance, const ExposureSettings& settings, std::uint64_t seed,
            std::uint64_t stream, Store store) {
  const double gain = exposure_gain(settings);
  const std::size_t n = radiance.data.size();
  parallel_for(n, 1 << 15, [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      double s = radiance.data[q] * gain;
      if (settings.noise) {
        const std::uint64_t h1 = hash3(seed, stream, 2 * q);
        const std::uint64_t h2 = hash3(seed, stream, 2 * q + 1);
        const double u1 = 1.0 - uniform_from_hash(h1);
        const double u2 = uniform_from_hash(h2);
        const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
        const double sigma = std::sqrt(std::max(s, 0.0) / settings.full_well +
                                       settings.read_noise * settings.read_noise);
        s += sigma * z;
      }
      store(q, std::clamp(s, 0.0, 1.0));
    }
  });
}

}  // namespace

Image expose_ldr(const Image& radiance, const ExposureSettings& settings, std::uint64_t seed,
                 std::uint64_t stream) {
  Image out(radiance.width, radiance.height, radiance.channels);
  expose(radiance, settings, seed, stream, [&](std::size_t q, double s) {
    const double code =
        settings.encoding == Encoding::srgb
            ? (s <= 0.0031308 ? 12.92 * s : 1.055 * std::pow(s, 1.0 / 2.4) - 0.055)
            : std::pow(s, 1.0 / 2.2);
    out.data[q] = static_cast<float>(std::round(code * 255.0) / 255.0);
  });
  return out;
}

Image expose_raw(const Image& radiance, const ExposureSettings& settings, std::uint64_t seed,
                 std::uint64_t stream) {
  Image out(radiance.width, radiance.height, radiance.channels);
  expose(radiance, settings, seed, stream,
         [&](std::size_t q, double s) { out.data[q] = static_cast<float>(s); });
  return out;
}

}  // namespace relight::synth
