#pragma once
/// \file
/// Seeded random streams. Every stream is derived from a user seed and a
/// stream index (a particle, a pose), so the numbers a stream produces do not
/// depend on how work is split over threads.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace incline {

/// A small, fast, portable generator (SplitMix64 steps on a 64-bit state).
/// The distributions are written out here rather than taken from <random>,
/// whose distributions differ between standard libraries.
class Rng {
 public:
  /// Stream `stream` of the generator family seeded with `seed`.
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0)
      : state_(mix(seed ^ mix(stream + 0x632BE59BD9B4E019ULL))) {}

  /// Next raw 64-bit value.
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix(state_);
  }

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11U) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Standard normal (Box-Muller; one draw per call, the pair's twin is dropped
  /// so that the stream has no hidden state).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

  /// Normal with the given mean and standard deviation.
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }

  std::uint64_t state_;
};

}  // namespace incline
