#pragma once
/// Deterministic, counter-based random numbers for the synthetic captures. Every value is a
/// pure function of (seed, stream, index), so results do not depend on thread scheduling, the
/// standard library's distributions, or the order in which pixels are visited.
#include <cmath>
#include <cstdint>

namespace relight::synth {

/// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// A hash of three integers (seed, stream, index).
constexpr std::uint64_t hash3(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return mix64(mix64(mix64(a) ^ b) ^ c);
}

/// Uniform double in [0, 1) from a 64-bit hash (53 high bits).
constexpr double uniform_from_hash(std::uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

/// A small sequential generator seeded from (seed, stream): uniform and normal variates.
class Random {
 public:
  Random(std::uint64_t seed, std::uint64_t stream) : state_(hash3(seed, stream, 0x5eed)) {}

  /// Uniform in [0, 1).
  double uniform() { return uniform_from_hash(mix64(state_++)); }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal variate (Box-Muller; one value per call, no cached state).
  double normal() {
    double u1 = 1.0 - uniform();  // in (0, 1], so the log is finite
    double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace relight::synth
