#include "report/display.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "io/image_io.h"

namespace relight::report {
namespace {
constexpr std::array<std::array<std::uint8_t, 3>, 9> kViridis = {{{68, 1, 84},
                                                                  {72, 40, 120},
                                                                  {62, 73, 137},
                                                                  {49, 104, 142},
                                                                  {38, 130, 142},
                                                                  {31, 158, 137},
                                                                  {53, 183, 121},
                                                                  {110, 206, 88},
                                                                  {253, 231, 37}}};
}  // namespace

Rgb8 to_display(const Image& image, bool linear, double scale) {
  Rgb8 out(image.width, image.height);
  const int ch = image.channels;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const float* p = image.pixel(x, y);
      std::uint8_t* q = out.px(x, y);
      for (int c = 0; c < 3; ++c) {
        float v = p[ch >= 3 ? c : 0];
        if (!std::isfinite(v)) v = 0.0f;
        if (linear) v = io::srgb_from_linear(static_cast<float>(v * scale));
        v = std::clamp(v, 0.0f, 1.0f);
        q[c] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
      }
    }
  return out;
}

double auto_exposure(const Image& linear) {
  std::vector<float> lum;
  lum.reserve(linear.pixel_count());
  const int ch = linear.channels;
  for (std::size_t i = 0; i < linear.pixel_count(); ++i) {
    const float* p = linear.data.data() + i * static_cast<std::size_t>(ch);
    const float l = ch >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
    if (std::isfinite(l) && l > 0.0f) lum.push_back(l);
  }
  if (lum.empty()) return 1.0;
  const std::size_t k = std::min(lum.size() - 1, lum.size() * 99 / 100);
  std::nth_element(lum.begin(), lum.begin() + static_cast<std::ptrdiff_t>(k), lum.end());
  const double p99 = lum[k];
  return p99 > 0.0 ? 1.0 / p99 : 1.0;
}

Rgb8 downscale(const Rgb8& image, int max_width, int max_height) {
  if (image.width <= max_width && image.height <= max_height) return image;
  const double f = std::max(static_cast<double>(image.width) / max_width,
                            static_cast<double>(image.height) / max_height);
  Rgb8 out(std::max(1, static_cast<int>(image.width / f)),
           std::max(1, static_cast<int>(image.height / f)));
  for (int y = 0; y < out.height; ++y) {
    const int y0 = y * image.height / out.height;
    const int y1 = std::max(y0 + 1, (y + 1) * image.height / out.height);
    for (int x = 0; x < out.width; ++x) {
      const int x0 = x * image.width / out.width;
      const int x1 = std::max(x0 + 1, (x + 1) * image.width / out.width);
      std::array<double, 3> sum{};
      for (int yy = y0; yy < y1; ++yy)
        for (int xx = x0; xx < x1; ++xx)
          for (int c = 0; c < 3; ++c) sum[static_cast<std::size_t>(c)] += image.px(xx, yy)[c];
      const double n = static_cast<double>((y1 - y0) * (x1 - x0));
      for (int c = 0; c < 3; ++c)
        out.px(x, y)[c] =
            static_cast<std::uint8_t>(std::lround(sum[static_cast<std::size_t>(c)] / n));
    }
  }
  return out;
}

std::array<std::uint8_t, 3> viridis(double t) {
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  const double x = t * (kViridis.size() - 1);
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(x), kViridis.size() - 2);
  const double f = x - static_cast<double>(i);
  std::array<std::uint8_t, 3> c{};
  for (int ch = 0; ch < 3; ++ch)
    c[ch] =
        static_cast<std::uint8_t>(std::lround(kViridis[i][ch] * (1 - f) + kViridis[i + 1][ch] * f));
  return c;
}

std::string viridis_css_gradient() {
  std::string s = "linear-gradient(to right";
  for (const auto& c : kViridis)
    s += ",rgb(" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) +
         ")";
  return s + ")";
}

std::string css_colour(double r, double g, double b) {
  auto c = [](double v) {
    return static_cast<int>(
        std::lround(255.0 * io::srgb_from_linear(static_cast<float>(
                                std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0))));
  };
  return fmt::format("rgb({},{},{})", c(r), c(g), c(b));
}

std::array<double, 3> palette(std::size_t k) {
  const double h = std::fmod(static_cast<double>(k) * 0.61803398875, 1.0) * 6.0;
  const double x = 1.0 - std::fabs(std::fmod(h, 2.0) - 1.0);
  std::array<double, 3> c{};
  switch (static_cast<int>(h)) {
    case 0:
      c = {1, x, 0};
      break;
    case 1:
      c = {x, 1, 0};
      break;
    case 2:
      c = {0, 1, x};
      break;
    case 3:
      c = {0, x, 1};
      break;
    case 4:
      c = {x, 0, 1};
      break;
    default:
      c = {1, 0, x};
      break;
  }
  for (double& v : c) v = 0.15 + 0.85 * v * v;  // linear, bright enough over dark maps
  return c;
}

}  // namespace relight::report
