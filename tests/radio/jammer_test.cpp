#include "radio/jammer.h"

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

}  // namespace
}  // namespace cosearch::radio
