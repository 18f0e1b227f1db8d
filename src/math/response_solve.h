#pragma once
/// Recovering a camera's response from exposure brackets: the samples (scene points seen
/// through several exposures), three solvers measured against each other, and the held-out
/// consistency that picks one of them.
///  - Debevec and Malik (SIGGRAPH 97): the log response g(z) = ln X on 256 codes by least
///    squares with a second-difference smoothness of stated weight lambda. The per-point log
///    radiances are eliminated exactly (Schur complement), so the system is 256 x 256 whatever
///    the number of samples.
///  - Robertson, Borman and Stevenson (ICIP 99): the linear response X(z) and the radiances by
///    alternating weighted means (Gauss-Seidel on the maximum-likelihood objective).
///  - Mitsunaga and Nayar (CVPR 99): X(M) = sum_n c_n M^n, M = z / 255, X(1) = 1, fitted to the
///    known exposure ratios of consecutive exposures of each point.
/// Every solver weights an observation by the hat weight, zero at and beyond the clipping
/// levels (`low`, `high` codes), and returns a non-decreasing 256-entry log table (g(128) = 0).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace relight::math {

/// Observations of scene points in one channel: point i was seen with codes
/// code[start[i] .. start[i+1]) under log exposures log_exposure[same range].
struct ResponseSamples {
  std::vector<std::uint32_t> start{0};
  std::vector<std::uint8_t> code;
  std::vector<double> log_exposure;
  int low = 0;     ///< codes <= low are dark: weight 0
  int high = 255;  ///< codes >= high are clipped: weight 0

  std::size_t points() const { return start.size() - 1; }
  /// Appends one point seen with `codes` under `log_t` (same length).
  void add_point(std::span<const std::uint8_t> codes, std::span<const double> log_t);
  /// The hat weight of code z in [0, 1]: 0 at and beyond low/high, 1 midway.
  double weight(int z) const;
  /// Points with even (part 0) or odd (part 1) index: a fit half and a held-out half.
  ResponseSamples half(int part) const;
};

/// Debevec-Malik with smoothness `lambda` (>= 0; the weight of lambda w(z) g''(z) = 0 against
/// the data rows w(z)(g(z) - ln E - ln t) = 0, as in the paper).
std::vector<double> solve_debevec_malik(const ResponseSamples& s, double lambda);

/// Robertson et al., `iterations` alternations (>= 1) from a linear start.
std::vector<double> solve_robertson(const ResponseSamples& s, int iterations = 30);

/// Mitsunaga-Nayar polynomial of degree `degree` (1..9) with known exposure ratios.
std::vector<double> solve_mitsunaga_nayar(const ResponseSamples& s, int degree);

/// How consistently log table `g` explains `s`: every point's log radiance is the weighted
/// mean of g(z) - ln t over its observations, and the result is the weighted RMS of the
/// residuals, in stops (log2). Observations of weight 0 do not count; 0 when none counts.
double response_residual_stops(const ResponseSamples& s, std::span<const double> g);

/// Makes `g` (256 entries) non-decreasing and finite, and shifts it so that g(128) = 0.
void normalise_log_response(std::vector<double>& g);

/// Legacy entry point: `codes` is pixels x images (row-major) of one channel under
/// `log_exposures`; Debevec-Malik with smoothness `lambda`.
std::vector<double> solve_debevec_malik(std::span<const std::uint8_t> codes, int pixels,
                                        std::span<const double> log_exposures, double lambda);

}  // namespace relight::math
