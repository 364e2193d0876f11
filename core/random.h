#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

// The random engine and the seed rules of the whole project, header-only so that des and
// learning (which may not use des) share one definition. Every distribution is our own, so
// the numbers are identical across standard libraries (std::*_distribution algorithms are
// not fixed by the standard); golden-value tests pin their first outputs
// (tests/des/random_test.cpp, tests/learning/rng_test.cpp).

namespace cosearch::core {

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

/// The seed of the stream named `name` of `seed`: splitmix64(seed ^ splitmix64(fnv1a64(name))).
/// Named streams ("radio.fading", "ppo.init", "mission.sensor/uav=1") mean that a new module
/// or a new draw shifts no other stream's numbers.
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::string_view name) {
  return splitmix64(seed ^ splitmix64(fnv1a64(name)));
}

/// The seed of episode `k` of a run seeded `seed`: stream "episode/k". The one rule by which
/// `cosearch run`, `cosearch train` and `cosearch serve` draw episode k (its layout, readings
/// and jammer phases), so that all three play the same episode k of a seed.
inline std::uint64_t episode_seed(std::uint64_t seed, std::uint64_t k) {
  return stream_seed(seed, "episode/" + std::to_string(k));
}

namespace detail {
/// Ziggurat tables for Exp(1) with 256 layers (Marsaglia and Tsang 2000, "The Ziggurat Method
/// for Generating Random Variables", J. Stat. Softw. 5(8), procedure zigset): k = acceptance
/// thresholds on a 32-bit draw, w = layer widths / 2^32, f = exp(-x) at the layer edges.
struct ExpZiggurat {
  std::uint32_t k[256];
  double w[256];
  double f[256];
  static constexpr double kR = 7.697117470131487;     // start of the tail
  static constexpr double kV = 3.949659822581572e-3;  // area of each layer
  ExpZiggurat() {
    constexpr double m = 4294967296.0;
    double de = kR, te = kR;
    const double q = kV / std::exp(-de);
    k[0] = static_cast<std::uint32_t>((de / q) * m);
    k[1] = 0;
    w[0] = q / m;
    w[255] = de / m;
    f[0] = 1.0;
    f[255] = std::exp(-de);
    for (int i = 254; i >= 1; --i) {
      de = -std::log(kV / de + std::exp(-de));
      k[i + 1] = static_cast<std::uint32_t>((de / te) * m);
      te = de;
      f[i] = std::exp(-de);
      w[i] = de / m;
    }
  }
};
inline const ExpZiggurat kExpZig;
}  // namespace detail

/// A random engine (xoshiro256**, Blackman and Vigna) with the project's own distributions.
/// Satisfies UniformRandomBitGenerator.
class Rng {
 public:
  using result_type = std::uint64_t;

  /// Seeds the four state words from `seed` through SplitMix64 (never all zero).
  explicit Rng(std::uint64_t seed = 0) {
    std::uint64_t x = seed;
    for (auto& w : s_) {
      x += 0x9E3779B97F4A7C15ULL;
      w = splitmix64(x);
    }
    if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
  }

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
  /// Uniform integer in [0, n), unbiased (Lemire, "Fast random integer generation in an
  /// interval", 2019: multiply-shift with rejection). n > 0.
  std::uint64_t uniform_int(std::uint64_t n) {
    __extension__ using U128 = unsigned __int128;
    U128 m = static_cast<U128>(next_u64()) * n;
    auto low = static_cast<std::uint64_t>(m);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        m = static_cast<U128>(next_u64()) * n;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }
  /// Exponential with the given mean, by the ziggurat method (256 layers): one 64-bit draw
  /// and a table look-up in 98.9% of calls, the exact tail by inversion otherwise.
  double exponential(double mean = 1.0) { return mean * standard_exponential(); }
  double standard_exponential() {
    const detail::ExpZiggurat& z = detail::kExpZig;
    for (;;) {
      const std::uint64_t u = next_u64();
      const auto i = static_cast<std::size_t>(u & 0xFF);   // layer: the low 8 bits
      const auto j = static_cast<std::uint32_t>(u >> 32);  // position: the high 32 bits
      const double x = j * z.w[i];
      if (j < z.k[i]) return x;                                             // in the rectangle
      if (i == 0) return detail::ExpZiggurat::kR - std::log1p(-uniform());  // the tail
      // The wedge: accept under the density exp(-x).
      if (z.f[i] + uniform() * (z.f[i - 1] - z.f[i]) < std::exp(-x)) return x;
    }
  }
  /// Standard normal by the Box-Muller transform (one value per call; the pair's second
  /// value is cached so that two calls consume two uniforms).
  double normal() {
    if (has_cached_) {
      has_cached_ = false;
      return cached_normal_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: the log stays finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586476925 * u2;
    cached_normal_ = r * std::sin(a);
    has_cached_ = true;
    return r * std::cos(a);
  }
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
  void set_state(const State& st) {
    for (int i = 0; i < 4; ++i) s_[i] = st.s[i];
    cached_normal_ = st.cached_normal;
    has_cached_ = st.has_cached_normal;
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double cached_normal_ = 0.0;
  bool has_cached_ = false;
};

}  // namespace cosearch::core
