// Portable random numbers for the synthetic world: std::mt19937_64 is specified bit-exactly by
// the standard, but std::uniform_real_distribution / normal_distribution are not (their output
// differs between standard libraries). So the distributions are written here from the raw
// engine output, and a given seed yields the same world with any conforming toolchain.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace rio10 {

class SynthRng {
 public:
  explicit SynthRng(std::uint64_t seed) : engine_(seed) {}

  // A child generator for an independent stream (e.g. one per scene or per scan), so adding
  // draws in one part of the generator does not change the others.
  SynthRng Fork(std::uint64_t salt) { return SynthRng(engine_() ^ (salt * 0x9E3779B97F4A7C15ull)); }
  std::uint64_t Bits() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  // Uniform integer in [lo, hi] (inclusive); modulo bias is below 2^-40 for the small ranges used.
  int UniformInt(int lo, int hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>(engine_() % span);
  }
  bool Bernoulli(double p) { return Uniform01() < p; }
  // Standard normal by Box-Muller (one value per call, the second one is dropped for simplicity).
  double Normal(double mean = 0.0, double stddev = 1.0) {
    const double u1 = 1.0 - Uniform01();  // (0, 1]
    const double u2 = Uniform01();
    return mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace rio10
