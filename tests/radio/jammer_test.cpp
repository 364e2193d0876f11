#include "radio/jammer.h"

#include <array>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace cosearch::radio {
namespace {

using namespace des::literals;

RadioConfig three_jammers(JammerPattern pattern) {
  RadioConfig c;
  c.jammer.pattern = pattern;
  c.jammer.phase = JammerPhase::kExplicit;
  c.jammer.start_channels = {0, 5, 15};
  return c;
}

TEST(Sweep, WrapsAtM) {
  EXPECT_EQ(sweep_channel(15, +1, 1, 16), 0);
  EXPECT_EQ(sweep_channel(0, -1, 1, 16), 15);
  EXPECT_EQ(sweep_channel(3, +1, 35, 16), 6);  // 3 + 35 = 38 = 2 x 16 + 6
  EXPECT_EQ(sweep_channel(3, -1, 35, 16), 0);  // 3 - 35 = -32 = -2 x 16
}

TEST(Sweep, WithOneSlotDwellTheJammedSetMovesUpOneChannelPerSlot) {
  des::Kernel k;
  const RadioConfig c = three_jammers(JammerPattern::kSweep);
  JammerBank bank(k, c, 3, des::SeedTree{1});
  const std::vector<int> start = {0, 5, 15};
  bank.restart(des::Time::zero(), start);
  for (int s = 0; s < 40; ++s) {
    k.run_until(des::Time::from_ms(100 * s + 50));  // the middle of slot s
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(bank.channel(j), (start[j] + s) % 16) << "slot " << s << " jammer " << j;
    }
  }
}

TEST(Sweep, DownwardSweepMovesDown) {
  des::Kernel k;
  RadioConfig c = three_jammers(JammerPattern::kSweep);
  c.jammer.direction = SweepDirection::kDown;
  JammerBank bank(k, c, 3, des::SeedTree{1});
  bank.restart(des::Time::zero(), std::vector<int>{0, 5, 15});
  k.run_until(150_ms);
  EXPECT_EQ(bank.channel(0), 15);
  EXPECT_EQ(bank.channel(1), 4);
  EXPECT_EQ(bank.channel(2), 14);
}

TEST(Sweep, DwellAndOffsetPlaceTheHops) {
  // dwell 1.3 slots = 130 ms, offset 0.5 slot = 50 ms: hops at 50 + 130 k ms, k >= 1.
  des::Kernel k;
  RadioConfig c = three_jammers(JammerPattern::kSweep);
  c.jammer.dwell_slots = 1.3;
  c.jammer.hop_offset_slots = 0.5;
  JammerBank bank(k, c, 3, des::SeedTree{1});
  bank.restart(des::Time::zero(), std::vector<int>{0, 5, 15});
  EXPECT_EQ(bank.next_hop(0), 180_ms);
  k.run_until(180_ms);
  EXPECT_EQ(bank.channel(0), 0);
  k.run_until(181_ms);
  EXPECT_EQ(bank.channel(0), 1);
  EXPECT_EQ(bank.next_hop(0), 310_ms);
  k.run_until(441_ms);  // hops at 310 and 440
  EXPECT_EQ(bank.channel(0), 3);
}

TEST(Sweep, RestartAfterTheEpochResumesTheSweep) {
  des::Kernel k;
  const RadioConfig c = three_jammers(JammerPattern::kSweep);
  JammerBank bank(k, c, 3, des::SeedTree{1});
  k.run_until(1050_ms);
  bank.restart(des::Time::zero(), std::vector<int>{0, 5, 15});  // epoch 0, now slot 10
  EXPECT_EQ(bank.channel(0), 10);
  EXPECT_EQ(bank.next_hop(0), 1100_ms);
}

TEST(Sweep, PredictedOccupancyOfASplitSlotSumsToOne) {
  des::Kernel k;
  RadioConfig c = three_jammers(JammerPattern::kSweep);
  c.jammer.dwell_slots = 1.3;
  c.jammer.hop_offset_slots = 0.5;
  JammerBank bank(k, c, 3, des::SeedTree{1});
  bank.restart(des::Time::zero(), std::vector<int>{0, 5, 10});
  k.run_until(100_ms);
  std::vector<double> share(16, 0.0);
  bank.predict_occupancy(100_ms, 200_ms, share);  // jammer 0: channel 0 until 180 ms, then 1
  EXPECT_NEAR(share[0], 0.8, 1e-12);
  EXPECT_NEAR(share[1], 0.2, 1e-12);
  EXPECT_NEAR(share[5], 0.8, 1e-12);
  EXPECT_NEAR(share[6], 0.2, 1e-12);
  EXPECT_NEAR(share[10], 0.8, 1e-12);
  EXPECT_NEAR(share[11], 0.2, 1e-12);
  double total = 0;
  for (double s : share) total += s;
  EXPECT_NEAR(total, 3.0, 1e-12);
}

TEST(RandomHop, NeverStaysAndIsReproducible) {
  des::Rng a(5), b(5);
  int c = 3;
  for (int i = 0; i < 1000; ++i) {
    const int n = random_hop_channel(c, 16, a);
    EXPECT_NE(n, c);
    EXPECT_TRUE(n >= 0 && n < 16);
    EXPECT_EQ(n, random_hop_channel(c, 16, b));
    c = n;
  }
}

TEST(RandomHop, PredictionOfTheNextHopIsExact) {
  des::Kernel k;
  const RadioConfig c = three_jammers(JammerPattern::kRandom);
  JammerBank bank(k, c, 3, des::SeedTree{9});
  bank.restart(des::Time::zero(), std::vector<int>{0, 5, 15});
  for (int s = 0; s < 50; ++s) {
    std::vector<double> share(16, 0.0);
    // Slot [100 s + 50, 100 s + 150) ms holds one hop at 100 (s + 1) ms.
    const des::Time t0 = des::Time::from_ms(100 * s + 50);
    k.run_until(t0);
    bank.predict_occupancy(t0, t0 + 100_ms, share);
    k.run_until(t0 + 60_ms);
    for (std::size_t j = 0; j < 3; ++j)
      EXPECT_GE(share[static_cast<std::size_t>(bank.channel(j))], 0.5);
  }
}

TEST(ChannelUsage, MostUsedRanksByCountThenChannel) {
  ChannelUsage u(8, 2, 3);
  u.add_slot(std::vector<int>{2, 5});
  u.add_slot(std::vector<int>{2, 6});
  u.add_slot(std::vector<int>{5, -1});
  EXPECT_EQ(u.count(2), 2);
  EXPECT_EQ(u.most_used(0, -1), 2);  // 2 and 5 both used twice: the lower first
  EXPECT_EQ(u.most_used(1, -1), 5);
  EXPECT_EQ(u.most_used(2, -1), 6);
  EXPECT_EQ(u.most_used(3, -1), -1);   // nothing else used
  u.add_slot(std::vector<int>{7, 7});  // drops the first slot {2, 5}
  EXPECT_EQ(u.count(2), 1);
  EXPECT_EQ(u.most_used(0, -1), 7);
}

TEST(Reactive, JamsTheMostUsedChannelsAtItsNextHop) {
  des::Kernel k;
  RadioConfig c = three_jammers(JammerPattern::kReactive);
  c.jammer.count = 2;
  c.jammer.start_channels = {0, 1};
  JammerBank bank(k, c, 3, des::SeedTree{1});
  bank.restart(des::Time::zero(), std::vector<int>{0, 1});
  bank.record_slot(std::vector<int>{9, 9, 4});
  k.run_until(150_ms);  // hop at 100 ms
  EXPECT_EQ(bank.channel(0), 9);
  EXPECT_EQ(bank.channel(1), 4);
}

// ---- fast-forward between windows ---------------------------------------------------------

TEST(FastForward, SweepResumeLandsOnTheClosedFormChannel) {
  // Hops at 100 ms k, k >= 1; resume at 9.5 s applies hops 1..95 (the one at 9.5 s too):
  // (3 + 95) mod 16 = 98 - 96 = 2; (0 + 95) mod 16 = 15; (15 + 95) mod 16 = 110 - 96 = 14.
  des::Kernel k;
  const RadioConfig c = three_jammers(JammerPattern::kSweep);
  JammerBank bank(k, c, 3, des::SeedTree{1});
  bank.restart(des::Time::zero(), std::vector<int>{3, 0, 15});
  bank.suspend();
  k.run_until(9500_ms);
  EXPECT_EQ(bank.channel(0), 3);  // nothing hopped while suspended
  EXPECT_EQ(k.events_processed(), 0u);
  bank.resume(9500_ms);
  EXPECT_EQ(bank.channel(0), 2);
  EXPECT_EQ(bank.channel(1), 15);
  EXPECT_EQ(bank.channel(2), 14);
  EXPECT_EQ(bank.next_hop(0), 9600_ms);
  k.run_until(9650_ms);  // the clock runs again: hop 96 at 9.6 s
  EXPECT_EQ(bank.channel(0), 3);
}

TEST(FastForward, SweepWithDwellOffsetAndDownwardDirection) {
  // Dwell 1.3 slots = 130 ms, offset 50 ms: hop k at 50 + 130 k ms. At 1000 ms the last is
  // k = 7 (960 ms); going down from 5, 0, 15: 5 - 7 = -2 -> 14, 0 - 7 -> 9, 15 - 7 = 8.
  // The next hop is k = 8 at 1090 ms.
  des::Kernel k;
  RadioConfig c = three_jammers(JammerPattern::kSweep);
  c.jammer.dwell_slots = 1.3;
  c.jammer.hop_offset_slots = 0.5;
  c.jammer.direction = SweepDirection::kDown;
  JammerBank bank(k, c, 3, des::SeedTree{1});
  bank.restart(des::Time::zero(), std::vector<int>{5, 0, 15});
  bank.suspend();
  k.run_until(1000_ms);
  bank.resume(1000_ms);
  EXPECT_EQ(bank.channel(0), 14);
  EXPECT_EQ(bank.channel(1), 9);
  EXPECT_EQ(bank.channel(2), 8);
  EXPECT_EQ(bank.next_hop(0), 1090_ms);
  // A resume exactly on a hop applies it: hop 8 at 1090 ms.
  bank.suspend();
  bank.resume(1090_ms);
  EXPECT_EQ(bank.channel(0), 13);
  EXPECT_EQ(bank.next_hop(0), 1220_ms);
}

TEST(FastForward, SweepSuspendedBetweenWindowsMatchesHopByHop) {
  // Windows of 10 slots every 10 s: at every slot of every window the suspended bank is on
  // the same channels, with the same next hop, as a bank whose every hop is an event.
  for (double offset : {0.0, 0.5}) {
    des::Kernel ka, kb;
    RadioConfig c = three_jammers(JammerPattern::kSweep);
    c.jammer.dwell_slots = 1.3;
    c.jammer.hop_offset_slots = offset;
    JammerBank a(ka, c, 3, des::SeedTree{1}), b(kb, c, 3, des::SeedTree{1});
    a.restart(des::Time::zero(), std::vector<int>{0, 5, 15});
    b.restart(des::Time::zero(), std::vector<int>{0, 5, 15});
    b.suspend();
    for (int w = 0; w < 20; ++w) {
      const des::Time t0 = des::Time::from_ms(10000 * w + 500);
      kb.run_until(t0);
      b.resume(t0);
      for (int s = 0; s <= 10; ++s) {
        // Just past each slot boundary, so a hop due on it has run in both banks.
        const des::Time t = t0 + des::Time::from_ms(100 * s) + des::Time::from_ns(1);
        ka.run_until(t);
        kb.run_until(t);
        for (std::size_t j = 0; j < 3; ++j) {
          ASSERT_EQ(a.channel(j), b.channel(j)) << "window " << w << " slot " << s;
          ASSERT_EQ(a.next_hop(j), b.next_hop(j));
        }
      }
      b.suspend();
    }
    EXPECT_LT(kb.events_processed() * 5, ka.events_processed());
  }
}

TEST(FastForward, RandomReturnProbabilityMatchesTheRecursion) {
  // q_{k+1} = (1 - q_k) / (M - 1), q_0 = 1. M = 4: 1, 0, 1/3, 2/9, 7/27.
  EXPECT_DOUBLE_EQ(random_return_probability(0, 4), 1.0);
  EXPECT_NEAR(random_return_probability(1, 4), 0.0, 1e-15);
  EXPECT_NEAR(random_return_probability(2, 4), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(random_return_probability(3, 4), 2.0 / 9.0, 1e-15);
  EXPECT_NEAR(random_return_probability(4, 4), 7.0 / 27.0, 1e-15);
  // M = 16: q_2 = 1/15; far out the chain forgets its start, q -> 1/M.
  EXPECT_NEAR(random_return_probability(2, 16), 1.0 / 15.0, 1e-15);
  EXPECT_NEAR(random_return_probability(90, 16), 1.0 / 16.0, 1e-15);
  EXPECT_DOUBLE_EQ(random_return_probability(7, 1), 1.0);
}

// Pearson's chi-square statistic of `counts` against `p` (sum 1) over n draws.
template <std::size_t M>
double chi_square(const std::array<int, M>& counts, const std::array<double, M>& p, int n) {
  double x2 = 0.0;
  for (std::size_t m = 0; m < M; ++m) {
    const double e = p[m] * n;
    x2 += (counts[m] - e) * (counts[m] - e) / e;
  }
  return x2;
}

TEST(FastForward, KStepRandomDrawFitsTheExactDistribution) {
  // 20000 draws of the channel 3 hops after channel 1, M = 4, seed 17. Exact law: back on 1
  // with q_3 = 2/9, each of the 3 others (1 - 2/9) / 3 = 7/27. Chi-square with 3 degrees of
  // freedom; at significance 0.001 the critical value is 16.27 (the fixed seed keeps the test
  // deterministic; a wrong law, e.g. the one-hop law that never stays, gives thousands).
  des::Rng rng(17);
  constexpr int kN = 20000;
  std::array<int, 4> counts{};
  for (int i = 0; i < kN; ++i) {
    ++counts[static_cast<std::size_t>(random_channel_after(1, 4, 3, rng))];
  }
  const std::array<double, 4> p = {7.0 / 27, 2.0 / 9, 7.0 / 27, 7.0 / 27};
  EXPECT_LT(chi_square(counts, p, kN), 16.27);
  const std::array<double, 4> one_hop = {1.0 / 3, 1e-9, 1.0 / 3, 1.0 / 3};
  EXPECT_GT(chi_square(counts, one_hop, kN), 1000.0);
}

TEST(FastForward, ResumedRandomJammerFollowsTheKStepLaw) {
  // A bank per seed 1..6000, one jammer from channel 0, suspended from its restart at 0 and
  // resumed at 250 ms: hops at 100 and 200 ms are due, so its channel has the 2-step law:
  // 0 with q_2 = 1/15, each other channel (14/15) / 15 = 14/225. Chi-square, 15 degrees of
  // freedom, critical value 37.70 at significance 0.001.
  RadioConfig c = three_jammers(JammerPattern::kRandom);
  c.jammer.count = 1;
  constexpr int kN = 6000;
  std::array<int, 16> counts{};
  for (int seed = 1; seed <= kN; ++seed) {
    des::Kernel k;
    JammerBank bank(k, c, 1, des::SeedTree{static_cast<std::uint64_t>(seed)});
    bank.restart(des::Time::zero(), std::vector<int>{0});
    bank.suspend();
    k.run_until(250_ms);
    bank.resume(250_ms);
    ++counts[static_cast<std::size_t>(bank.channel(0))];
  }
  std::array<double, 16> p{};
  p.fill(14.0 / 225.0);
  p[0] = 1.0 / 15.0;
  EXPECT_LT(chi_square(counts, p, kN), 37.70);
}

TEST(FastForward, OneDueRandomHopDrawsWhatTheEventWouldHave) {
  // Back-to-back slots (resume one hop later each time) consume the same draws as hop by hop.
  des::Kernel ka, kb;
  const RadioConfig c = three_jammers(JammerPattern::kRandom);
  JammerBank a(ka, c, 3, des::SeedTree{4}), b(kb, c, 3, des::SeedTree{4});
  a.restart(des::Time::zero(), std::vector<int>{0, 5, 15});
  b.restart(des::Time::zero(), std::vector<int>{0, 5, 15});
  for (int s = 1; s <= 100; ++s) {
    const des::Time t = des::Time::from_ms(100 * s);
    b.suspend();
    kb.run_until(t);
    b.resume(t);  // the hop at t applied in one step, as in a slot starting at t
    ka.run_until(t + des::Time::from_ns(1));  // the hop at t run as an event
    for (std::size_t j = 0; j < 3; ++j) ASSERT_EQ(a.channel(j), b.channel(j)) << "slot " << s;
  }
}

TEST(FastForward, ReactiveJammerNeedsOnlyItsFrozenMemory) {
  // Between windows no slot is recorded, so every hop picks the same most-used channels:
  // 40 skipped hops equal one. UAVs used 9, 9, 4: jammer 0 -> 9, jammer 1 -> 4.
  des::Kernel ka, kb;
  RadioConfig c = three_jammers(JammerPattern::kReactive);
  c.jammer.count = 2;
  JammerBank a(ka, c, 3, des::SeedTree{1}), b(kb, c, 3, des::SeedTree{1});
  a.restart(des::Time::zero(), std::vector<int>{0, 1});
  b.restart(des::Time::zero(), std::vector<int>{0, 1});
  a.record_slot(std::vector<int>{9, 9, 4});
  b.record_slot(std::vector<int>{9, 9, 4});
  b.suspend();
  ka.run_until(4050_ms);
  kb.run_until(4050_ms);
  b.resume(4050_ms);
  EXPECT_EQ(b.channel(0), 9);
  EXPECT_EQ(b.channel(1), 4);
  EXPECT_EQ(a.channel(0), b.channel(0));
  EXPECT_EQ(a.channel(1), b.channel(1));
  EXPECT_EQ(a.next_hop(0), b.next_hop(0));
}

}  // namespace
}  // namespace cosearch::radio
