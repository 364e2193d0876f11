#include "radio/channel_policy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "des/error.h"
#include "radio/slot_engine.h"

namespace cosearch::radio {
namespace {

// --- the genie on hand-made states ----------------------------------------------------------

struct State {
  int n, m;
  std::vector<double> share, free_rate, signal;
  double noise = 1e-13, bandwidth = 1e6;
  GenieView view() const { return GenieView{share, free_rate, signal, noise, bandwidth}; }
};

// True sum rate of an assignment (MODEL §4, Eq. 11 and 16; a jammed channel carries nothing).
double sum_rate(const State& s, const std::vector<int>& ch) {
  double total = 0.0;
  for (int i = 0; i < s.n; ++i) {
    const int c = ch[static_cast<std::size_t>(i)];
    if (c < 0 || s.share[static_cast<std::size_t>(c)] >= 1.0) continue;
    double interference = s.noise;
    for (int k = 0; k < s.n; ++k) {
      if (k != i && ch[static_cast<std::size_t>(k)] == c)
        interference += s.signal[static_cast<std::size_t>(k)];
    }
    total += s.bandwidth * std::log2(1.0 + s.signal[static_cast<std::size_t>(i)] / interference);
  }
  return total;
}

double brute_best(const State& s) {
  std::vector<int> ch(static_cast<std::size_t>(s.n), 0);
  double best = 0.0;
  while (true) {
    best = std::max(best, sum_rate(s, ch));
    int i = 0;
    while (i < s.n && ++ch[static_cast<std::size_t>(i)] == s.m)
      ch[static_cast<std::size_t>(i++)] = 0;
    if (i == s.n) break;
  }
  return best;
}

State random_state(des::Rng& rng, int n, int m, int jammed) {
  State s{n, m, std::vector<double>(static_cast<std::size_t>(m), 0.0), {}, {}};
  for (int k = 0; k < jammed; ++k) s.share[rng.uniform_int(static_cast<std::uint64_t>(m))] = 1.0;
  for (int i = 0; i < n; ++i) {
    // Received powers from -55 dBm (above the GCS) to -110 dBm (far away).
    const double sig = std::pow(10.0, rng.uniform(-14.0, -8.5));
    s.signal.push_back(sig);
    s.free_rate.push_back(s.bandwidth * std::log2(1.0 + sig / s.noise));
  }
  return s;
}

std::vector<int> genie_choice(const State& s, std::vector<int> prev = {}) {
  GeniePolicy g(s.n, s.m);
  if (prev.empty()) prev.assign(static_cast<std::size_t>(s.n), kNoChannel);
  const GenieView v = s.view();
  std::vector<double> rssi(static_cast<std::size_t>(s.n * s.m), -100.0);
  SlotContext ctx{.slot = 0,
                  .uav_count = s.n,
                  .channel_count = s.m,
                  .previous_channels = prev,
                  .rssi_dbm = rssi,
                  .noise_dbm = -100.0,
                  .genie = &v};
  std::vector<int> out(static_cast<std::size_t>(s.n));
  g.choose(ctx, out);
  return out;
}

TEST(Genie, NeverUsesAJammedChannelOrSharesWhileEnoughAreFree) {
  des::Rng rng(3);
  for (int rep = 0; rep < 300; ++rep) {
    const int n = 1 + static_cast<int>(rng.uniform_int(5));
    const int m = n + 3 + static_cast<int>(rng.uniform_int(10));
    State s = random_state(rng, n, m, 3);  // at most 3 jammed: >= n free
    const std::vector<int> ch = genie_choice(s);
    for (int i = 0; i < n; ++i) {
      const int c = ch[static_cast<std::size_t>(i)];
      ASSERT_TRUE(c >= 0 && c < m);
      EXPECT_LT(s.share[static_cast<std::size_t>(c)], 1.0);
      for (int k = 0; k < i; ++k) EXPECT_NE(c, ch[static_cast<std::size_t>(k)]);
    }
  }
}

TEST(Genie, MatchesBruteForceOverAllAssignmentsOnSmallCases) {
  des::Rng rng(11);
  for (int rep = 0; rep < 400; ++rep) {
    const int n = 1 + static_cast<int>(rng.uniform_int(4));
    const int m = n + static_cast<int>(rng.uniform_int(3));
    // Up to m - n channels jammed, so that distinct free channels exist (the model's situation, MODEL §4).
    const int jammed = static_cast<int>(rng.uniform_int(static_cast<std::uint64_t>(m - n + 1)));
    State s = random_state(rng, n, m, jammed);
    const double best = brute_best(s);
    EXPECT_NEAR(sum_rate(s, genie_choice(s)), best, best * 1e-9) << "n=" << n << " m=" << m;
  }
}

TEST(Genie, StaysNearTheOptimumWhenFewerFreeChannelsThanUavsRemain) {
  // Outside the model's situation sharing is forced; the genie's greedy placement of the UAVs left
  // on jammed channels is a heuristic there. Printed, and asserted loosely.
  des::Rng rng(5);
  double worst = 1.0, total_got = 0.0, total_best = 0.0;
  for (int rep = 0; rep < 400; ++rep) {
    const int n = 2 + static_cast<int>(rng.uniform_int(3));
    const int m = n + static_cast<int>(rng.uniform_int(2));
    State s = random_state(rng, n, m, 0);
    const int free_channels =
        1 + static_cast<int>(rng.uniform_int(static_cast<std::uint64_t>(n - 1)));
    for (int c = free_channels; c < m; ++c) s.share[static_cast<std::size_t>(c)] = 1.0;
    const double best = brute_best(s);
    const double got = sum_rate(s, genie_choice(s));
    worst = std::min(worst, got / best);
    total_got += got;
    total_best += best;
  }
  std::printf("scarce channels: genie / brute force = %.5f overall, %.5f worst case\n",
              total_got / total_best, worst);
  EXPECT_GE(total_got / total_best, 0.99);
  EXPECT_GE(worst, 0.95);
}

TEST(Genie, SharesAFreeChannelRatherThanSitOnAJammedOne) {
  // Two UAVs at 2.5 km (-102.96 dBm), one free channel of two: sharing gives 2 x 0.418 Mbit/s,
  // more than 0.591 Mbit/s alone.
  const double sig = std::pow(10.0, -13.296);
  State s{2, 2, {1.0, 0.0}, {}, {sig, sig}};
  for (double x : s.signal) s.free_rate.push_back(1e6 * std::log2(1 + x / 1e-13));
  const std::vector<int> ch = genie_choice(s);
  EXPECT_EQ(ch, (std::vector<int>{1, 1}));
  EXPECT_NEAR(sum_rate(s, ch), 2 * 0.418e6, 2 * 0.418e3);
}

TEST(Genie, KeepsThePreviousChannelAmongEqualOptima) {
  State s{1, 4, {0, 0, 0, 0}, {1e6}, {1e-13}};
  EXPECT_EQ(genie_choice(s, {2}), (std::vector<int>{2}));
  EXPECT_EQ(genie_choice(s, {3}), (std::vector<int>{3}));
}

TEST(Policies, FactoryKnowsEveryNameAndRejectsOthers) {
  for (std::string_view name : channel_policy_names()) {
    EXPECT_EQ(make_channel_policy(name, PolicyOptions{})->name(), name);
  }
  EXPECT_THROW(make_channel_policy("psychic", PolicyOptions{}), InputError);
}

TEST(Policies, FixedAndRoundRobinUseDistinctChannels) {
  std::vector<int> prev(3, kNoChannel), out(3);
  std::vector<double> rssi(48, -100.0);
  SlotContext ctx{.slot = 7,
                  .uav_count = 3,
                  .channel_count = 16,
                  .previous_channels = prev,
                  .rssi_dbm = rssi,
                  .noise_dbm = -100.0,
                  .genie = nullptr};
  FixedPolicy().choose(ctx, out);
  EXPECT_EQ(out, (std::vector<int>{0, 5, 10}));
  RoundRobinPolicy().choose(ctx, out);
  EXPECT_EQ(out, (std::vector<int>{7, 12, 1}));
}

TEST(Policies, SenseAvoidNeverPicksAChannelItSawJammed) {
  std::vector<int> prev = {4, 4}, out(2);
  std::vector<double> rssi(32, -100.0);
  for (int c : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}) {
    rssi[static_cast<std::size_t>(c)] = -40.0;
    rssi[16 + static_cast<std::size_t>(c)] = -40.0;
  }
  SlotContext ctx{.slot = 0,
                  .uav_count = 2,
                  .channel_count = 16,
                  .previous_channels = prev,
                  .rssi_dbm = rssi,
                  .noise_dbm = -100.0,
                  .genie = nullptr};
  SenseAvoidPolicy p(des::Rng(1), 16, 10.0, false);
  for (int rep = 0; rep < 200; ++rep) {
    p.choose(ctx, out);
    for (int c : out) EXPECT_GE(c, 13);
  }
}

// --- the paper scenario through the slot engine ----------------------------------------------

struct Tally {
  long uav_slots = 0, clean = 0, jammed = 0, collided = 0, switched = 0;
  double bits = 0.0;
  static void observe(void* ctx, const SlotResult& s) {
    auto* t = static_cast<Tally*>(ctx);
    for (const UavSlotResult& u : s.uavs) {
      ++t->uav_slots;
      t->clean += (!u.jammed && !u.collided) ? 1 : 0;
      t->jammed += u.jammed ? 1 : 0;
      t->collided += u.collided ? 1 : 0;
      t->switched += u.switched ? 1 : 0;
      t->bits += u.rate_bps * 0.1;
    }
  }
  double fraction(long x) const { return static_cast<double>(x) / static_cast<double>(uav_slots); }
};

// MODEL §1 / §5: 3 UAVs held at uniform positions per episode, 16 channels, 3 jammers sweeping
// up one channel per slot from seed-drawn phases; each episode starts with an idle slot.
// 10 episodes x 1000 slots = 10,000 slots. Positions, phases and fading come from streams that
// do not depend on the policy, so every policy sees the same jammers and fading.
Tally run_paper(std::string_view policy, std::uint64_t seed = 2025) {
  const RadioConfig cfg;
  des::Kernel kernel;
  const des::SeedTree seeds(seed);
  SlotEngine engine(kernel, cfg, 3, seeds);
  PolicyOptions opt;
  opt.rng = seeds.stream("radio.policy");
  auto p = make_channel_policy(policy, opt);
  engine.set_policy(*p);
  des::Rng layout = seeds.stream("test.episode");
  Tally t;
  for (int ep = 0; ep < 10; ++ep) {
    std::vector<UavPosition> pos;
    for (int i = 0; i < 3; ++i)
      pos.push_back({layout.uniform(0, 5000), layout.uniform(0, 5000), 100.0});
    engine.set_uav_positions(pos);
    engine.start_jammers(kernel.now(), jammer_start_channels(cfg, layout));
    engine.reset_observations();
    engine.set_slot_observer(nullptr, nullptr);
    engine.step_idle_slot();
    engine.set_slot_observer(&Tally::observe, &t);
    engine.run_slots(kernel.now(), 1000);
  }
  return t;
}

TEST(PaperScenario, ReferencePoliciesLandNearSpecFractions) {
  struct Row {
    const char* name;
    double spec;  // MODEL §4 reference fraction of UAV-slots neither jammed nor collided
  };
  const Row rows[] = {{"random", 0.72},      {"fixed", 0.83},
                      {"sense-avoid", 0.70}, {"sense-avoid-sticky", -1},
                      {"round-robin", -1},   {"sweep-predict", 1.00},
                      {"genie", 1.00}};
  std::printf("%-20s %8s %8s %8s %8s %8s %10s\n", "policy", "clean", "spec", "jammed", "collided",
              "switched", "Mbit/slot");
  for (const Row& r : rows) {
    const Tally t = run_paper(r.name);
    std::printf("%-20s %8.3f %8.2f %8.3f %8.3f %8.3f %10.4f\n", r.name, t.fraction(t.clean), r.spec,
                t.fraction(t.jammed), t.fraction(t.collided), t.fraction(t.switched),
                t.bits / 1e4 / 1e6);
    if (r.spec > 0) {
      EXPECT_NEAR(t.fraction(t.clean), r.spec, 0.05) << r.name;
    }
  }
}

TEST(PaperScenario, GenieIsNeverJammedNorCollided) {
  const Tally t = run_paper("genie");
  EXPECT_EQ(t.uav_slots, 30000);
  EXPECT_EQ(t.jammed, 0);
  EXPECT_EQ(t.collided, 0);
}

TEST(PaperScenario, SweepPredictReaches99PercentOfTheGenieSumRate) {
  const Tally genie = run_paper("genie");
  const Tally sweep = run_paper("sweep-predict");
  std::printf("sweep-predict / genie sum rate = %.5f\n", sweep.bits / genie.bits);
  EXPECT_GE(sweep.bits / genie.bits, 0.99);
}

// Sum rate of sweep-predict over the genie's on 3000 slots of `cfg` (fixed positions).
double sweep_over_genie(const RadioConfig& cfg, std::uint64_t seed = 7) {
  double bits[2] = {0, 0};
  const char* names[2] = {"genie", "sweep-predict"};
  for (int k = 0; k < 2; ++k) {
    des::Kernel kernel;
    SlotEngine engine(kernel, cfg, 3, des::SeedTree(seed));
    auto p = make_channel_policy(names[k], PolicyOptions{});
    engine.set_policy(*p);
    engine.set_uav_positions(
        std::vector<UavPosition>{{1000, 1000, 100}, {4000, 2500, 100}, {2500, 2600, 100}});
    engine.start_jammers(des::Time::zero());
    engine.step_idle_slot();
    Tally t;
    engine.set_slot_observer(&Tally::observe, &t);
    engine.run_slots(kernel.now(), 3000);
    bits[k] = t.bits;
  }
  return bits[1] / bits[0];
}

TEST(PaperScenario, SweepPredictCopesWithAnUnknownDwellDirectionAndPhaseOffset) {
  // The policy is told none of these: it sees only the RSSI.
  struct Variant {
    double dwell, offset;
    SweepDirection dir;
  };
  for (const Variant& v :
       {Variant{1.3, 0.4, SweepDirection::kDown}, Variant{0.5, 0.2, SweepDirection::kUp},
        Variant{2.0, 0.0, SweepDirection::kUp}, Variant{3.7, 1.1, SweepDirection::kDown}}) {
    RadioConfig cfg;
    cfg.jammer.dwell_slots = v.dwell;
    cfg.jammer.hop_offset_slots = v.offset;
    cfg.jammer.direction = v.dir;
    const double ratio = sweep_over_genie(cfg);
    std::printf("dwell %.1f offset %.1f %s: sweep-predict / genie = %.5f\n", v.dwell, v.offset,
                std::string(to_string(v.dir)).c_str(), ratio);
    EXPECT_GE(ratio, 0.98);
  }
}

TEST(PaperScenario, SweepPredictHandlesJammersSharingAChannel) {
  RadioConfig cfg;
  cfg.jammer.phase = JammerPhase::kExplicit;
  cfg.jammer.start_channels = {4, 4, 9};
  EXPECT_GE(sweep_over_genie(cfg), 0.99);
}

}  // namespace
}  // namespace cosearch::radio
