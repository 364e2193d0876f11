#pragma once

#include <compare>
#include <cstdint>
#include <limits>

#include <fmt/format.h>

namespace cosearch::des {

/// Simulation time: a strong type over signed 64-bit nanoseconds (about +-292 years).
/// There is no floating-point time in the queue; `seconds()` converts for output only.
class Time {
 public:
  constexpr Time() = default;

  static constexpr Time from_ns(std::int64_t ns) { return Time{ns}; }
  static constexpr Time from_us(std::int64_t us) { return Time{us * 1000}; }
  static constexpr Time from_ms(std::int64_t ms) { return Time{ms * 1000 * 1000}; }
  static constexpr Time from_s(std::int64_t s) { return Time{s * 1000 * 1000 * 1000}; }
  /// Rounds to the nearest nanosecond; for parsing scenario values given in seconds.
  static Time from_seconds(double s);
  static constexpr Time max() { return Time{std::numeric_limits<std::int64_t>::max()}; }
  static constexpr Time zero() { return Time{0}; }

  constexpr std::int64_t ns() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }
  constexpr double milliseconds() const { return static_cast<double>(ns_) * 1e-6; }

  constexpr auto operator<=>(const Time&) const = default;

  constexpr Time& operator+=(Time o) { ns_ += o.ns_; return *this; }
  constexpr Time& operator-=(Time o) { ns_ -= o.ns_; return *this; }
  friend constexpr Time operator+(Time a, Time b) { return Time{a.ns_ + b.ns_}; }
  friend constexpr Time operator-(Time a, Time b) { return Time{a.ns_ - b.ns_}; }
  friend constexpr Time operator-(Time a) { return Time{-a.ns_}; }
  friend constexpr Time operator*(Time a, std::int64_t k) { return Time{a.ns_ * k}; }
  friend constexpr Time operator*(std::int64_t k, Time a) { return Time{a.ns_ * k}; }
  /// Integer division of durations: how many whole `b` fit in `a` (truncates toward zero).
  friend constexpr std::int64_t operator/(Time a, Time b) { return a.ns_ / b.ns_; }
  friend constexpr Time operator/(Time a, std::int64_t k) { return Time{a.ns_ / k}; }
  friend constexpr Time operator%(Time a, Time b) { return Time{a.ns_ % b.ns_}; }

 private:
  constexpr explicit Time(std::int64_t ns) : ns_{ns} {}
  std::int64_t ns_ = 0;
};

/// The ratio a / b of two durations as a double (for weights such as sub-slot fractions).
constexpr double ratio(Time a, Time b) {
  return static_cast<double>(a.ns()) / static_cast<double>(b.ns());
}

namespace literals {
constexpr Time operator""_ns(unsigned long long v) { return Time::from_ns(static_cast<std::int64_t>(v)); }
constexpr Time operator""_us(unsigned long long v) { return Time::from_us(static_cast<std::int64_t>(v)); }
constexpr Time operator""_ms(unsigned long long v) { return Time::from_ms(static_cast<std::int64_t>(v)); }
constexpr Time operator""_s(unsigned long long v) { return Time::from_s(static_cast<std::int64_t>(v)); }
}  // namespace literals

}  // namespace cosearch::des

/// Formats as seconds with nanosecond precision, trailing zeros trimmed: "10.1s", "0.0000005s".
template <>
struct fmt::formatter<cosearch::des::Time> {
  constexpr auto parse(fmt::format_parse_context& ctx) { return ctx.begin(); }
  template <class Ctx>
  auto format(cosearch::des::Time t, Ctx& ctx) const {
    std::int64_t ns = t.ns();
    const bool neg = ns < 0;
    std::uint64_t mag = neg ? 0 - static_cast<std::uint64_t>(ns) : static_cast<std::uint64_t>(ns);
    std::uint64_t whole = mag / 1000000000ULL;
    std::uint64_t frac = mag % 1000000000ULL;
    if (frac == 0) return fmt::format_to(ctx.out(), "{}{}s", neg ? "-" : "", whole);
    int digits = 9;
    while (frac % 10 == 0) {
      frac /= 10;
      --digits;
    }
    return fmt::format_to(ctx.out(), "{}{}.{:0{}}s", neg ? "-" : "", whole, frac, digits);
  }
};
