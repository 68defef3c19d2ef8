// Rng: the simulation's random number generator, passed explicitly (never global).
//
// xoshiro256** seeded through SplitMix64, with its own uniform and normal draws, so a given
// seed produces the same dataset on every platform and standard library (std::normal_
// distribution is implementation-defined). DeriveSeed gives independent streams per robot and
// frame, which keeps output identical whatever the number of worker threads.
// An Rng object is not thread-safe; give each thread or frame its own.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>

namespace cmap::sim {

inline uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A seed for the stream identified by `ids` (e.g. {robot_id, frame, kStreamLidar}).
inline uint64_t DeriveSeed(uint64_t seed, std::initializer_list<uint64_t> ids) {
  uint64_t state = seed;
  uint64_t out = SplitMix64(state);
  for (uint64_t id : ids) {
    state ^= id + 0x632BE59BD9B4E019ull + (out << 6);
    out = SplitMix64(state);
  }
  return out;
}

class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (auto& s : s_) s = SplitMix64(seed);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double Uniform() { return (Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal: Marsaglia's polar method, keeping the second value of each pair (one
  // log and one sqrt per two draws; it was ~7 % of a lidar scan with Box-Muller per draw).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }
  double Normal(double stddev) { return stddev * Normal(); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace cmap::sim
