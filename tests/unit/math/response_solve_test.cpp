// The three response solvers against a known camera curve (the truth is the curve that made
// the codes, evaluated analytically here), and the held-out choice between them.
#include "math/response_solve.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "math/response_calibrate.h"

using namespace relight;
using namespace relight::math;

namespace {

// An S-shaped camera: code = 255 (0.7 v + 0.3 (3v^2 - 2v^3)), v = X^(1/2.2).
double code_of(double x) {
  const double v = std::pow(std::clamp(x, 0.0, 1.0), 1 / 2.2);
  return 255.0 * (0.7 * v + 0.3 * (3 * v * v - 2 * v * v * v));
}

ResponseSamples samples(int points, int images, double stops, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-9.0, 1.0);
  std::normal_distribution<double> n(0.0, noise);
  ResponseSamples s;
  std::vector<std::uint8_t> codes(static_cast<std::size_t>(images));
  std::vector<double> lt(static_cast<std::size_t>(images));
  for (int i = 0; i < points; ++i) {
    const double e = std::exp2(u(rng));
    for (int k = 0; k < images; ++k) {
      lt[static_cast<std::size_t>(k)] = std::log(std::exp2(stops * (k - images / 2)));
      const double z = std::round(code_of(e * std::exp(lt[static_cast<std::size_t>(k)])) + n(rng));
      codes[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::clamp(z, 0.0, 255.0));
    }
    s.add_point(codes, lt);
  }
  return s;
}

// Max error in stops of g against the truth over codes 20..235, after g's free scale.
double curve_error(const std::vector<double>& g) {
  std::vector<double> truth(256);
  for (int z = 0; z < 256; ++z) {
    double lo = 0, hi = 1;
    for (int i = 0; i < 60; ++i) ((code_of(0.5 * (lo + hi)) < z) ? lo : hi) = 0.5 * (lo + hi);
    truth[static_cast<std::size_t>(z)] = std::log(std::max(0.5 * (lo + hi), 1e-9));
  }
  const double shift = truth[128] - g[128];
  double worst = 0;
  for (int z = 20; z <= 235; ++z)
    worst = std::max(worst, std::abs(g[static_cast<std::size_t>(z)] + shift -
                                     truth[static_cast<std::size_t>(z)]) / std::log(2.0));
  return worst;
}

}  // namespace

TEST_CASE("the solvers recover an S-shaped camera curve on codes 20..235, and the best is chosen") {
  const ResponseSamples s = samples(3000, 5, 1.5, 0.5, 7);
  const auto dm = solve_debevec_malik(s, 10.0);
  const auto rb = solve_robertson(s);
  const auto mn = solve_mitsunaga_nayar(s, 6);
  // Measured: Debevec-Malik 0.02 stops at worst; Robertson (0.52) and Mitsunaga-Nayar (0.28)
  // are weaker at the dark end of a 10-stop scene, and their held-out residual says so.
  CHECK(curve_error(dm) < 0.1);
  CHECK(curve_error(rb) < 0.7);
  CHECK(curve_error(mn) < 0.4);
  CHECK(response_residual_stops(s, dm) < response_residual_stops(s, rb));
  CHECK(response_residual_stops(s, dm) < response_residual_stops(s, mn));
  for (const auto* g : {&dm, &rb, &mn}) {
    CHECK((*g)[128] == doctest::Approx(0.0));
    for (std::size_t z = 1; z < 256; ++z) CHECK((*g)[z] >= (*g)[z - 1]);
  }
  // A wrong curve (linear) explains the samples much worse than the solved ones.
  std::vector<double> lin(256);
  for (int z = 0; z < 256; ++z) lin[static_cast<std::size_t>(z)] = std::log((z + 0.5) / 128.5);
  CHECK(response_residual_stops(s, lin) > 3 * response_residual_stops(s, dm));
}

TEST_CASE("a too-low polynomial degree fits worse than a high one (the residual can fail)") {
  const ResponseSamples s = samples(2000, 4, 2.0, 0.5, 3);
  CHECK(response_residual_stops(s, solve_mitsunaga_nayar(s, 1)) >
        1.5 * response_residual_stops(s, solve_mitsunaga_nayar(s, 6)));
}

TEST_CASE("weights are zero at clipping: clipped codes never move the curve") {
  ResponseSamples s = samples(1500, 4, 2.0, 0.0, 5);
  const auto before = solve_debevec_malik(s, 10.0);
  // Points seen only at 0 or 255 carry no weight.
  for (int i = 0; i < 500; ++i) {
    const std::uint8_t c[4] = {255, 255, 255, 255}, d[4] = {0, 0, 0, 0};
    const double lt[4] = {-3, -1, 1, 3};
    s.add_point(c, lt);
    s.add_point(d, lt);
  }
  const auto after = solve_debevec_malik(s, 10.0);
  for (int z = 10; z < 246; ++z)
    CHECK(after[static_cast<std::size_t>(z)] ==
          doctest::Approx(before[static_cast<std::size_t>(z)]).epsilon(1e-6));
  CHECK(s.weight(0) == 0.0);
  CHECK(s.weight(255) == 0.0);
}
