#include "synth/truth_rotations.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/core.hpp>

#include "math/latlong.h"
#include "math/sphere.h"
#include "synth/colour.h"
#include "base/parallel.h"
#include "synth/shading.h"

namespace relight::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// The map's pixels are constant-radiance patches, integrated by the midpoint rule on F x G
/// sub-samples each: F sub-columns (the fine phi grid, t = 0..N-1, N = F W, sample t at
/// phi = -pi + (t + 0.5) 2 pi / N) and G sub-rows. Per map row, the radiance x solid angle / F
/// of each column is repeated over its F samples and transformed (CCS-packed spectra, H x N,
/// CV_64F); a pixel's kernel row is the sub-row-weighted sum of its kernel over the G sub-rows.
struct MapSpectra {
  int width = 0, height = 0, oversample = 1, subrows = 1, n = 0;
  cv::Mat rows[3];
  // Per map row j and sub-row g (index j * G + g): the sub-row centre's sin/cos theta and its
  // share of the row's solid angle.
  std::vector<double> sin_theta, cos_theta, share;
  std::vector<double> sin_phi, cos_phi;  // per fine sample t
};

MapSpectra map_spectra(const Image& map, int min_shifts, int min_rows) {
  MapSpectra m;
  m.width = map.width;
  m.height = map.height;
  m.oversample = std::max(1, (min_shifts + map.width - 1) / map.width);
  m.subrows = std::max(1, (min_rows + map.height - 1) / map.height);
  m.n = map.width * m.oversample;
  for (int c = 0; c < 3; ++c) m.rows[c] = cv::Mat::zeros(map.height, m.n, CV_64F);
  for (int j = 0; j < map.height; ++j) {
    const double sa = math::latlong_pixel_solid_angle(j, map.width, map.height);
    for (int i = 0; i < map.width; ++i)
      for (int c = 0; c < 3; ++c)
        for (int f = 0; f < m.oversample; ++f)
          m.rows[c].at<double>(j, i * m.oversample + f) = map.pixel(i, j)[c] * sa / m.oversample;
    const double t0 = kPi * j / map.height, t1 = kPi * (j + 1) / map.height;
    for (int g = 0; g < m.subrows; ++g) {
      const double a = t0 + (t1 - t0) * g / m.subrows, b = t0 + (t1 - t0) * (g + 1) / m.subrows;
      const double th = 0.5 * (a + b);
      m.sin_theta.push_back(std::sin(th));
      m.cos_theta.push_back(std::cos(th));
      m.share.push_back((std::cos(a) - std::cos(b)) / (std::cos(t0) - std::cos(t1)));
    }
  }
  for (int c = 0; c < 3; ++c) cv::dft(m.rows[c], m.rows[c], cv::DFT_ROWS);
  for (int t = 0; t < m.n; ++t) {
    const double phi = -kPi + 2.0 * kPi * (t + 0.5) / m.n;
    m.sin_phi.push_back(std::sin(phi));
    m.cos_phi.push_back(std::cos(phi));
  }
  return m;
}

/// Per thread: the kernel rows and the spectra being summed.
struct PixelWork {
  cv::Mat kd, ks, product, sum, acc[2][3], x, out;
};

/// Row range [first, last] (inclusive; first > last when empty) where `keep` holds.
template <typename Keep>
void row_range(int height, const Keep& keep, int& first, int& last) {
  first = height;
  last = -1;
  for (int j = 0; j < height; ++j)
    if (keep(j)) {
      first = std::min(first, j);
      last = j;
    }
}

/// The radiance of one pixel under the N shifts (out: 3 rows of N doubles, channel-major).
void pixel_shifts(const MapSpectra& m, const math::Vec3& n, const float* kd, const float* ks,
                  double exponent, PixelWork& w) {
  const math::Vec3 r = reflect(kViewDirection, n);
  const double rho_n = std::sqrt(n.x * n.x + n.z * n.z);
  const double theta_r = std::acos(std::clamp(r.y, -1.0, 1.0));
  const bool specular = ks[0] > 0.0f || ks[1] > 0.0f || ks[2] > 0.0f;
  const double t_cut = lobe_threshold(exponent);
  const double lobe_radius = std::acos(std::clamp(t_cut, 0.0, 1.0));
  const double norm = (exponent + 1.0) / (2.0 * kPi);
  const int g_n = m.subrows;
  int d0, d1, s0, s1;
  // Map rows any of whose sub-rows the upper hemisphere of n reaches (max over phi of n.d > 0).
  row_range(m.height,
            [&](int j) {
              for (int g = 0; g < g_n; ++g) {
                const std::size_t q = static_cast<std::size_t>(j * g_n + g);
                if (n.y * m.cos_theta[q] + rho_n * m.sin_theta[q] > 0.0) return true;
              }
              return false;
            },
            d0, d1);
  // Map rows with a sub-row within the lobe's radius of r in latitude (the angle to r is at
  // least the difference in latitude).
  row_range(m.height,
            [&](int j) {
              if (!specular || j < d0 || j > d1) return false;
              for (int g = 0; g < g_n; ++g) {
                const std::size_t q = static_cast<std::size_t>(j * g_n + g);
                const double th = std::atan2(m.sin_theta[q], m.cos_theta[q]);
                if (std::abs(th - theta_r) <= lobe_radius + 1e-9) return true;
              }
              return false;
            },
            s0, s1);
  for (auto& a : w.acc)
    for (auto& c : a) c = cv::Mat::zeros(1, m.n, CV_64F);
  auto accumulate = [&](cv::Mat& k, int first, int last, int which) {
    if (first > last) return;
    cv::dft(k, k, cv::DFT_ROWS);
    for (int c = 0; c < 3; ++c) {
      cv::mulSpectrums(k, m.rows[c].rowRange(first, last + 1), w.product, cv::DFT_ROWS, true);
      cv::reduce(w.product, w.sum, 0, cv::REDUCE_SUM, CV_64F);
      w.acc[which][c] += w.sum;
    }
  };
  if (d0 <= d1) {
    w.kd = cv::Mat::zeros(d1 - d0 + 1, m.n, CV_64F);
    for (int j = d0; j <= d1; ++j) {
      double* row = w.kd.ptr<double>(j - d0);
      for (int g = 0; g < g_n; ++g) {
        const std::size_t q = static_cast<std::size_t>(j * g_n + g);
        const double a = n.y * m.cos_theta[q], b = m.sin_theta[q], sh = m.share[q];
        for (int t = 0; t < m.n; ++t)
          row[t] += sh * std::max(0.0, a + b * (n.x * m.sin_phi[t] + n.z * m.cos_phi[t]));
      }
    }
    accumulate(w.kd, d0, d1, 0);
  }
  if (s0 <= s1) {
    w.ks = cv::Mat::zeros(s1 - s0 + 1, m.n, CV_64F);
    for (int j = s0; j <= s1; ++j) {
      double* row = w.ks.ptr<double>(j - s0);
      for (int g = 0; g < g_n; ++g) {
        const std::size_t q = static_cast<std::size_t>(j * g_n + g);
        const double a = n.y * m.cos_theta[q], b = m.sin_theta[q], sh = m.share[q];
        const double ar = r.y * m.cos_theta[q];
        for (int t = 0; t < m.n; ++t) {
          const double cn = a + b * (n.x * m.sin_phi[t] + n.z * m.cos_phi[t]);
          const double cr = ar + b * (r.x * m.sin_phi[t] + r.z * m.cos_phi[t]);
          // shading.h's integrand, as integrate_normals evaluates it.
          if (cn > 0.0 && cr > t_cut && cr > 0.0) row[t] += sh * norm * std::pow(cr, exponent);
        }
      }
    }
    accumulate(w.ks, s0, s1, 1);
  }
  w.out.create(3, m.n, CV_64F);
  for (int c = 0; c < 3; ++c) {
    w.x = w.acc[0][c] * (kd[c] / kPi) + w.acc[1][c] * static_cast<double>(ks[c]);
    cv::Mat row = w.out.row(c);
    cv::dft(w.x, row, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
  }
}

}  // namespace

std::vector<Image> render_rotations(const SurfaceBuffer& s, const Image& envmap,
                                    const std::vector<double>& rotations,
                                    const std::string& env_name,
                                    const RotationTruthOptions& options) {
  check_envmap(envmap, env_name);
  const MapSpectra m = map_spectra(envmap, options.min_shifts, options.min_rows);
  std::vector<Image> frames(rotations.size(), Image(s.width, s.height, 3, 0.0f));
  // Each rotation as a fractional shift on the N-sample grid.
  std::vector<int> lo(rotations.size());
  std::vector<double> frac(rotations.size());
  for (std::size_t k = 0; k < rotations.size(); ++k) {
    double u = rotations[k] / (2.0 * kPi) * m.n;
    u -= std::floor(u / m.n) * m.n;
    lo[k] = std::min(static_cast<int>(std::floor(u)), m.n - 1);
    frac[k] = u - lo[k];
  }
  std::vector<std::size_t> pixels;
  for (std::size_t p = 0; p < s.pixel_count(); ++p)
    if (s.hit(p)) pixels.push_back(p);
  std::atomic<std::size_t> done{0};
  parallel_for(pixels.size(), 16, [&](std::size_t begin, std::size_t end) {
    PixelWork w;
    for (std::size_t q = begin; q < end; ++q) {
      if (options.progress && (++done % 256 == 0))
        options.progress(static_cast<double>(done.load()) / static_cast<double>(pixels.size()));
      const std::size_t p = pixels[q];
      const math::Vec3 n{s.normal[3 * p], s.normal[3 * p + 1], s.normal[3 * p + 2]};
      pixel_shifts(m, n, &s.albedo[3 * p], &s.specular[3 * p],
                   s.exponents[static_cast<std::size_t>(s.lobe[p])], w);
      for (std::size_t k = 0; k < rotations.size(); ++k) {
        const int a = lo[k], b = (lo[k] + 1) % m.n;
        for (int c = 0; c < 3; ++c) {
          const double* row = w.out.ptr<double>(c);
          // FFT rounding may leave -1e-17 where the integrand is 0: radiance is >= 0.
          frames[k].data[3 * p + c] =
              static_cast<float>(std::max(0.0, (1.0 - frac[k]) * row[a] + frac[k] * row[b]));
        }
      }
    }
  });
  return frames;
}

}  // namespace relight::synth
