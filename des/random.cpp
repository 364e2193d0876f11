#include "des/random.h"

#include <fmt/format.h>

namespace cosearch::des {

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& w : s_) {
    x += 0x9E3779B97F4A7C15ULL;
    w = splitmix64(x);
  }
  if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
}

std::uint64_t Rng::uniform_int(std::uint64_t n) {
  // Lemire, "Fast random integer generation in an interval" (2019).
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

namespace {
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
const ExpZiggurat kExpZig;
}  // namespace

double Rng::standard_exponential() {
  for (;;) {
    const std::uint64_t u = next_u64();
    const auto i = static_cast<std::size_t>(u & 0xFF);       // layer: the low 8 bits
    const auto j = static_cast<std::uint32_t>(u >> 32);       // position: the high 32 bits
    const double x = j * kExpZig.w[i];
    if (j < kExpZig.k[i]) return x;                           // inside the layer's rectangle
    if (i == 0) return ExpZiggurat::kR - std::log1p(-uniform());  // the tail beyond kR
    // The wedge: accept under the density exp(-x).
    if (kExpZig.f[i] + uniform() * (kExpZig.f[i - 1] - kExpZig.f[i]) < std::exp(-x)) return x;
  }
}

double Rng::normal() {
  if (has_cached_) {
    has_cached_ = false;
    return cached_normal_;
  }
  // Box-Muller on (0,1] x [0,1): u1 > 0 keeps the log finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 6.283185307179586476925 * u2;
  cached_normal_ = r * std::sin(a);
  has_cached_ = true;
  return r * std::cos(a);
}

void Rng::set_state(const State& st) {
  for (int i = 0; i < 4; ++i) s_[i] = st.s[i];
  cached_normal_ = st.cached_normal;
  has_cached_ = st.has_cached_normal;
}

Rng SeedTree::stream(std::string_view name, std::uint64_t index) const {
  return Rng{derive(fmt::format("{}/{}", name, index))};
}

SeedTree SeedTree::child(std::string_view name, std::uint64_t index) const {
  return SeedTree{derive(fmt::format("{}/{}", name, index))};
}

}  // namespace cosearch::des
