#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace edwards {

// The one random generator of a run, seeded from the scene. Uniform numbers are made here
// from the raw 64-bit output, not by the standard library's distributions, whose results differ
// between implementations: the same seed gives the same run everywhere.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0, without modulo bias.
  std::uint64_t below(std::uint64_t n);

  // The generator's full state as text, for checkpoints.
  std::string state() const;
  void set_state(const std::string& text);

 private:
  std::mt19937_64 engine_;
};

}  // namespace edwards
