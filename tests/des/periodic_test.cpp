#include "des/periodic.h"

#include <vector>

#include <gtest/gtest.h>

namespace cosearch::des {
namespace {
using namespace literals;

struct Ticks {
  Kernel* kernel;
  std::vector<std::pair<std::uint64_t, Time>> seen;
  std::uint64_t stop_at = 1000;
  PeriodicClock* clock = nullptr;
  void on_tick(std::uint64_t tick) {
    seen.emplace_back(tick, kernel->now());
    if (tick == stop_at) clock->stop();
  }
};

TEST(PeriodicClock, TicksAtPhasePlusMultiplesOfPeriod) {
  Kernel k;
  Ticks t{&k, {}};
  auto clock = PeriodicClock::for_object(k, t, "hop");
  clock.start(/*first=*/30_ms, /*period=*/130_ms);
  k.run_until(500_ms);
  // 30, 160, 290, 420 ms: a jammer hop with dwell 1.3 slots and phase 0.3 slots.
  ASSERT_EQ(t.seen.size(), 4u);
  EXPECT_EQ(t.seen[0], std::make_pair(std::uint64_t{0}, 30_ms));
  EXPECT_EQ(t.seen[3], std::make_pair(std::uint64_t{3}, 420_ms));
  EXPECT_TRUE(clock.running());
  EXPECT_EQ(k.pending(), 1u);  // exactly one tick pending
}

TEST(PeriodicClock, StopFromInsideTheCallback) {
  Kernel k;
  Ticks t{&k, {}};
  auto clock = PeriodicClock::for_object(k, t);
  t.clock = &clock;
  t.stop_at = 2;
  clock.start(0_ms, 100_ms);
  k.run();
  EXPECT_EQ(t.seen.size(), 3u);
  EXPECT_FALSE(clock.running());
  EXPECT_EQ(k.pending(), 0u);
}

TEST(PeriodicClock, RestartCancelsThePendingTick) {
  Kernel k;
  Ticks t{&k, {}};
  auto clock = PeriodicClock::for_object(k, t);
  clock.start(0_ms, 100_ms);
  k.run_until(150_ms);  // ticks at 0 and 100
  clock.start(200_ms, 1_s, /*first_tick=*/10);
  k.run_until(1300_ms);  // ticks at 200 and 1200
  ASSERT_EQ(t.seen.size(), 4u);
  EXPECT_EQ(t.seen[2], std::make_pair(std::uint64_t{10}, 200_ms));
  EXPECT_EQ(t.seen[3], std::make_pair(std::uint64_t{11}, 1200_ms));
  EXPECT_THROW(clock.start(2_s, 0_ms), std::invalid_argument);
}

}  // namespace
}  // namespace cosearch::des
