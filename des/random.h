#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace cosearch::des {

/// SplitMix64 finaliser: a bijective 64-bit mix (Steele, Lea, Flood 2014).
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// 64-bit FNV-1a of a string: stable across platforms and standard libraries.
constexpr std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
  return h;
}

/// A random engine (xoshiro256**, Blackman and Vigna) with the project's own distributions,
/// so that the numbers are identical across standard libraries (std::*_distribution
/// algorithms are not fixed by the standard). Satisfies UniformRandomBitGenerator.
class Rng {
 public:
  using result_type = std::uint64_t;

  /// Seeds the four state words from `seed` through SplitMix64 (never all zero).
  explicit Rng(std::uint64_t seed = 0);

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }

  result_type operator()() { return next_u64(); }

  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), unbiased (Lemire's multiply-shift with rejection). n > 0.
  std::uint64_t uniform_int(std::uint64_t n);
  /// Exponential with the given mean, by the ziggurat method (Marsaglia and Tsang 2000,
  /// 256 layers): one 64-bit draw and a table look-up in 98.9% of calls, the exact tail by
  /// inversion otherwise.
  double exponential(double mean = 1.0) { return mean * standard_exponential(); }
  double standard_exponential();
  /// Standard normal by the Box-Muller transform (one value per call; the pair's second
  /// value is cached so that two calls consume two uniforms).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  /// true with probability p (p outside [0,1] saturates).
  bool bernoulli(double p) { return uniform() < p; }

  /// The full engine state, for checkpoints; restoring it continues the same stream.
  struct State {
    std::uint64_t s[4];
    double cached_normal;
    bool has_cached_normal;
  };
  State state() const { return {{s_[0], s_[1], s_[2], s_[3]}, cached_normal_, has_cached_}; }
  void set_state(const State& st);

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double cached_normal_ = 0.0;
  bool has_cached_ = false;
};

/// Derives independent, reproducible random streams from one scenario seed and a stream
/// name ("radio.fading", "radio.jammer/2", "mission.sensor/uav=1"). Named streams mean a
/// new module shifts no other module's numbers.
class SeedTree {
 public:
  explicit SeedTree(std::uint64_t seed) : seed_{seed} {}

  std::uint64_t seed() const { return seed_; }
  /// The 64-bit seed of stream `name`: splitmix64(seed ^ splitmix64(fnv1a64(name))).
  std::uint64_t derive(std::string_view name) const {
    return splitmix64(seed_ ^ splitmix64(fnv1a64(name)));
  }
  /// An engine for stream `name`.
  Rng stream(std::string_view name) const { return Rng{derive(name)}; }
  /// An engine for stream "name/index" (per agent, per jammer, per episode).
  Rng stream(std::string_view name, std::uint64_t index) const;
  /// A child tree for a sub-scope (for example one episode): its streams differ from ours.
  SeedTree child(std::string_view name, std::uint64_t index) const;

 private:
  std::uint64_t seed_;
};

/// The seeds of episode `k` of a run seeded `seed`: SeedTree(seed).child("episode", k). The
/// one rule by which `cosearch run`, `cosearch train` and `cosearch serve` draw episode k
/// (its layout, readings and jammer phases), so that all three play the same episode k.
inline SeedTree episode_seeds(std::uint64_t seed, std::uint64_t k) {
  return SeedTree(seed).child("episode", k);
}

}  // namespace cosearch::des
