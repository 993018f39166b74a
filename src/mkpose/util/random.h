// Deterministic random numbers: a seeded SplitMix64 stream and stateless
// hashes, so that what is drawn depends only on the seed and never on the
// standard library's distributions (which differ between implementations).
// The synthetic generator draws everything from it (synth/random.h), and so
// does the labelling's skeleton perturbation (mvs/label.h).
#pragma once

#include <cmath>
#include <cstdint>

namespace mkpose {

inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline uint64_t HashCombine(uint64_t a, uint64_t b) {
  return SplitMix64(a ^ SplitMix64(b));
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(SplitMix64(seed)) {}
  uint64_t Next() { return state_ = SplitMix64(state_); }
  // [0, 1)
  double Uniform() { return (Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal (Box-Muller).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  uint64_t state_;
};

}  // namespace mkpose
