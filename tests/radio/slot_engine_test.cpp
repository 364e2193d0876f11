#include "radio/slot_engine.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "radio/channel_model.h"
#include "radio/units.h"
#include "tests/support/allocation_counter.h"

namespace cosearch::radio {
namespace {

using namespace des::literals;

// The GCS stands at the centre (2500, 2500) of the 5 km area; UAVs fly at H = 100 m.
constexpr UavPosition kEast2_5Km{5000.0, 2500.0, 100.0};  // r = 2.5 km
constexpr UavPosition kWest2_5Km{0.0, 2500.0, 100.0};     // r = 2.5 km
constexpr UavPosition kAboveGcs{2500.0, 2500.0, 100.0};   // r = 0

RadioConfig jammers_at(std::vector<int> start, std::vector<Point> pos) {
  RadioConfig c;
  c.jammer.count = static_cast<int>(start.size());
  c.jammer.phase = JammerPhase::kExplicit;
  c.jammer.start_channels = std::move(start);
  c.jammer.positions_m = std::move(pos);
  c.jammer.fading = false;  // f = 1, as MODEL §4's check values
  return c;
}

struct Rig {
  des::Kernel kernel;
  SlotEngine engine;
  ExternalPolicy policy;
  Rig(const RadioConfig& cfg, std::vector<UavPosition> uavs, std::uint64_t seed = 1)
      : engine(kernel, cfg, uavs.size(), des::SeedTree{seed}),
        policy(static_cast<int>(uavs.size())) {
    engine.set_uav_positions(uavs);
    engine.set_policy(policy);
    engine.start_jammers(des::Time::zero());
  }
  const SlotResult& step(std::vector<int> channels) {
    policy.set_channels(channels);
    return engine.step_slot();
  }
};

double rate_of(double sinr_db) { return shannon_rate_bps(db_to_linear(sinr_db), 1e6); }

TEST(SlotEngine, UavAt2_5KmOnAFreeChannelGetsMinus2_96dBAnd0_591Mbps) {
  Rig rig(jammers_at({}, {}), {kEast2_5Km});
  const SlotResult& s = rig.step({4});
  ASSERT_EQ(s.uavs.size(), 1u);
  EXPECT_NEAR(s.uavs[0].sinr_db, -2.96, 0.01);
  EXPECT_NEAR(s.uavs[0].rate_bps, 0.591e6, 0.591e3);
  EXPECT_FALSE(s.uavs[0].jammed);
  EXPECT_FALSE(s.uavs[0].collided);
  EXPECT_EQ(s.sub_intervals.size(), 1u);
  EXPECT_NEAR(rig.engine.free_rate_bps()[0], s.uavs[0].rate_bps, 1e-6);
}

TEST(SlotEngine, JammedChannelSinrIsMinus64_5dBAt2_5Km) {
  // Jammer 1 km from the GCS on channel 3: -38.46 dBm against the UAV's -102.96 dBm.
  Rig rig(jammers_at({3}, {{3500.0, 2500.0}}), {kEast2_5Km, kAboveGcs});
  const SlotResult& s = rig.step({3, 7});
  EXPECT_NEAR(s.uavs[0].sinr_db, -64.5, 0.01);
  EXPECT_TRUE(s.uavs[0].jammed);
  EXPECT_LT(s.uavs[0].rate_bps, 1.0);  // 1e6 log2(1 + 3.5e-7) = 0.51 bit/s
  EXPECT_FALSE(s.uavs[1].jammed);
  EXPECT_NEAR(s.uavs[1].sinr_db, 44.53, 0.01);
  // Straight above the GCS on the jammed channel (the sweep has moved to 4):
  // 23 - 78.47 + 38.46 = -17.0 dB.
  const SlotResult& t = rig.step({7, 4});
  EXPECT_NEAR(t.uavs[1].sinr_db, -17.0, 0.02);
  EXPECT_TRUE(t.uavs[1].jammed);
  EXPECT_TRUE(t.uavs[1].switched);
}

TEST(SlotEngine, TwoUavsAt2_5KmOnOneChannelEachKeep0_418Mbps) {
  Rig rig(jammers_at({}, {}), {kEast2_5Km, kWest2_5Km});
  const SlotResult& s = rig.step({2, 2});
  for (const UavSlotResult& u : s.uavs) {
    EXPECT_NEAR(u.rate_bps, 0.418e6, 0.418e3);
    EXPECT_TRUE(u.collided);
    EXPECT_FALSE(u.jammed);
  }
  // What UAV 0 observes on channel 2: the other UAV's -102.96 dBm plus the -100 dBm noise,
  // 10 lg(10^-10.296 + 10^-10) + 30 = -98.22 dBm; an idle channel shows the noise floor.
  EXPECT_NEAR(s.rssi_dbm[2], -98.22, 0.01);
  EXPECT_NEAR(s.rssi_dbm[0], -100.0, 1e-9);
}

TEST(SlotEngine, AUavNearTheGcsCapturesASharedChannel) {
  Rig rig(jammers_at({}, {}), {kAboveGcs, kEast2_5Km});
  const SlotResult& s = rig.step({2, 2});
  // 44.53 dB signal against the other's -102.96 dBm: SINR = -55.47 - 10 lg(10^-10.296 + 10^-10)
  // = 42.75 dB; the far UAV sees -102.96 + 55.47 = -47.5 dB.
  EXPECT_NEAR(s.uavs[0].sinr_db, 42.75, 0.01);
  EXPECT_NEAR(s.uavs[1].sinr_db, -47.49, 0.01);
}

TEST(SlotEngine, JammedSetMovesUpOneChannelPerSlot) {
  const std::vector<int> start = {0, 5, 15};
  Rig rig(jammers_at(start, {{3500, 2500}, {2500, 4000}, {1000, 1000}}),
          {kEast2_5Km, kWest2_5Km, kAboveGcs});
  for (int s = 0; s < 40; ++s) {
    const std::vector<int> ch = {s % 16, (s + 1) % 16, (s + 6) % 16};
    const SlotResult& r = rig.step(ch);
    for (std::size_t i = 0; i < 3; ++i) {
      bool expect = false;
      for (int st : start) expect = expect || (st + s) % 16 == ch[i];
      EXPECT_EQ(r.uavs[i].jammed, expect) << "slot " << s << " uav " << i;
    }
    EXPECT_EQ(r.sub_intervals.size(), 1u);
  }
}

TEST(SlotEngine, HopOnASlotBoundaryTakesEffectBeforeTheSlotStarts) {
  Rig rig(jammers_at({0}, {{3500, 2500}}), {kEast2_5Km});
  EXPECT_FALSE(rig.step({1}).uavs[0].jammed);  // slot 0: jammer on 0
  const SlotResult& s1 = rig.step({1});        // the hop at 100 ms puts it on 1
  EXPECT_TRUE(s1.uavs[0].jammed);
  ASSERT_EQ(s1.sub_intervals.size(), 1u);
  EXPECT_EQ(s1.sub_intervals[0].start, 100_ms);
  EXPECT_EQ(s1.sub_intervals[0].length, 100_ms);
  EXPECT_FALSE(rig.step({1}).uavs[0].jammed);
}

TEST(SlotEngine, ASlotSplitByAHopIsRatedPiecewise) {
  // Dwell 1.3 slots, offset 0.5 slot: the first hop is at 180 ms, inside slot 1 [100, 200).
  RadioConfig c = jammers_at({0}, {{3500, 2500}});
  c.jammer.dwell_slots = 1.3;
  c.jammer.hop_offset_slots = 0.5;
  Rig rig(c, {kEast2_5Km, kWest2_5Km});
  const SlotResult& s0 = rig.step({0, 1});
  EXPECT_EQ(s0.sub_intervals.size(), 1u);
  const SlotResult& s = rig.step({0, 1});
  ASSERT_EQ(s.sub_intervals.size(), 2u);
  EXPECT_EQ(s.sub_intervals[0].length, 80_ms);
  EXPECT_EQ(s.sub_intervals[1].length, 20_ms);
  EXPECT_EQ(s.sub_intervals[0].length + s.sub_intervals[1].length, s.length);
  // UAV 0 is jammed for 80 ms then free; UAV 1 free then jammed for 20 ms.
  const double jam_db = -64.5, free_db = -2.96;
  EXPECT_NEAR(s.sub_sinr_db[0], jam_db, 0.01);
  EXPECT_NEAR(s.sub_sinr_db[1], free_db, 0.01);
  EXPECT_NEAR(s.sub_sinr_db[2], free_db, 0.01);
  EXPECT_NEAR(s.sub_sinr_db[3], jam_db, 0.01);
  const double free_bps = rig.engine.free_rate_bps()[0];
  const double jam_bps = shannon_rate_bps(db_to_linear(s.sub_sinr_db[0]), 1e6);
  EXPECT_NEAR(s.uavs[0].rate_bps, 0.8 * jam_bps + 0.2 * free_bps, 1e-6);
  EXPECT_NEAR(s.uavs[1].rate_bps, 0.8 * free_bps + 0.2 * jam_bps, 1e-6);
  EXPECT_TRUE(s.uavs[0].jammed && s.uavs[1].jammed);
  // The reported SINR is the one whose Shannon rate is the slot mean.
  EXPECT_NEAR(rate_of(s.uavs[1].sinr_db), s.uavs[1].rate_bps, 1e-3);
}

TEST(SlotEngine, UploadWindowComparesDataWithTau0TimesRmax) {
  // Jammers on 0, 1, 2 sweeping up: in slots 0..9 they cover {s, s+1, s+2}, so channel 5 is
  // jammed in slots 3, 4, 5 (7 of 10 slots usable, 0.7 < tau_0 = 0.9) and channel 15 never.
  RadioConfig c = jammers_at({0, 1, 2}, {{3500, 2500}, {2500, 4000}, {1000, 1000}});
  c.sensing_slot = false;  // the paper's window of N_c slots alone
  Rig rig(c, {kEast2_5Km, kWest2_5Km});
  rig.policy.set_channels(std::vector<int>{5, 15});
  const WindowResult& w = rig.engine.run_window(des::Time::zero());
  EXPECT_EQ(w.slots, 10);
  const double r_max = 10 * rig.engine.free_rate_bps()[0] * 0.1;  // 591 kbit
  EXPECT_NEAR(w.uavs[0].r_max_bits, r_max, 1e-6);
  EXPECT_NEAR(w.uavs[0].r_max_bits, 591e3, 591.0);
  EXPECT_NEAR(w.uavs[0].data_bits, 0.7 * r_max, 1.0);  // + 3 jammed slots at ~0.5 bit/s
  EXPECT_FALSE(w.uavs[0].mu);
  EXPECT_NEAR(w.uavs[1].data_bits, w.uavs[1].r_max_bits, 1e-6);
  EXPECT_TRUE(w.uavs[1].mu);
  EXPECT_EQ(rig.kernel.now(), 1_s);
}

TEST(SlotEngine, SensingSlotListensThenTheUploadSlotsFollow) {
  // Jammers on 0, 1, 2 sweeping up, a window at 0: the sensing slot [0, 100 ms) has no UAV
  // on air, and its RSSI shows channels 0, 1, 2 jammed (the first upload slot's observation);
  // upload slots 1..10 [0.1, 1.1 s) see jammers on {s, s+1, s+2}, so channel 5 is jammed in
  // slots 3, 4, 5: 7 of 10 usable, R = 0.7 R_max, R_max = N_c = 10 slots of the free rate.
  RadioConfig c = jammers_at({0, 1, 2}, {{3500, 2500}, {2500, 4000}, {1000, 1000}});
  Rig rig(c, {kEast2_5Km, kWest2_5Km});
  rig.policy.set_channels(std::vector<int>{5, 15});
  struct Seen {
    std::vector<int> listen;        // listen_only per slot
    std::vector<double> rssi0;      // UAV 0's RSSI after the sensing slot
    int uavs_on_air_in_sensing = 0;
  } seen;
  rig.engine.set_slot_observer(
      +[](void* v, const SlotResult& r) {
        auto& s = *static_cast<Seen*>(v);
        s.listen.push_back(r.listen_only ? 1 : 0);
        if (r.listen_only) {
          s.rssi0.assign(r.rssi_dbm.begin(), r.rssi_dbm.begin() + 16);
          for (const auto& u : r.uavs) s.uavs_on_air_in_sensing += u.channel >= 0;
        }
      },
      &seen);
  const WindowResult& w = rig.engine.run_window(des::Time::zero());
  EXPECT_EQ(seen.listen, (std::vector<int>{1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(seen.uavs_on_air_in_sensing, 0);
  for (int m = 0; m < 16; ++m) {
    if (m <= 2) EXPECT_GT(seen.rssi0[static_cast<std::size_t>(m)], -70.0) << m;
    else EXPECT_DOUBLE_EQ(seen.rssi0[static_cast<std::size_t>(m)], -100.0) << m;
  }
  EXPECT_EQ(w.slots, 10);
  const double r_max = 10 * rig.engine.free_rate_bps()[0] * 0.1;
  EXPECT_NEAR(w.uavs[0].r_max_bits, r_max, 1e-6);
  EXPECT_NEAR(w.uavs[0].data_bits, 0.7 * r_max, 1.0);
  EXPECT_NEAR(w.uavs[1].data_bits, w.uavs[1].r_max_bits, 1e-6);
  EXPECT_EQ(rig.kernel.now(), 1100_ms);
}

TEST(SlotEngine, ScheduledWindowReportsAtTheEndOfItsLastSlot) {
  RadioConfig cfg = jammers_at({0}, {{3500, 2500}});
  cfg.sensing_slot = false;
  Rig rig(cfg, {kEast2_5Km});
  rig.policy.set_channels(std::vector<int>{8});
  struct Seen {
    des::Kernel* k;
    des::Time at;
    int calls = 0;
    bool mu = false;
  } seen{&rig.kernel, {}, 0, false};
  rig.engine.schedule_window(
      3_s,
      [](void* c, const WindowResult& w) {
        auto* s = static_cast<Seen*>(c);
        s->at = s->k->now();
        ++s->calls;
        s->mu = w.uavs[0].mu;
      },
      &seen);
  rig.kernel.run_until(10_s);
  EXPECT_EQ(seen.calls, 1);
  EXPECT_EQ(seen.at, 4_s);
  EXPECT_TRUE(seen.mu);  // channel 8 is jammed in slot 40 only (30..39 cover channels 14..7)
}

TEST(SlotEngine, FastForwardRatesEveryWindowSlotAsHopByHop) {
  // Twelve windows of 10 slots, one every 10 s, with fading on and hops inside the slots
  // (dwell 1.3, offset 0.5) and on the boundaries (dwell 1, offset 0): every slot's rates,
  // SINRs, sub-intervals, RSSI and jammer channels are bit-identical with the jammers
  // fast-forwarded between windows and with every hop an event; the events are far fewer.
  for (double dwell : {1.0, 1.3}) {
    RadioConfig c = jammers_at({0, 5, 15}, {{3500, 2500}, {2500, 4000}, {1000, 1000}});
    c.jammer.fading = true;
    c.jammer.dwell_slots = dwell;
    c.jammer.hop_offset_slots = dwell == 1.0 ? 0.0 : 0.5;
    // Windows of exactly the 10 upload slots timed below (the sensing slot would make them 11
    // and the next window would start inside this one's run).
    c.sensing_slot = false;
    RadioConfig slow = c;
    slow.jammer.fast_forward = false;
    Rig ff(c, {kEast2_5Km, kWest2_5Km, kAboveGcs}, 7);
    Rig hop(slow, {kEast2_5Km, kWest2_5Km, kAboveGcs}, 7);
    // The jammer channels as an observer (the recorder) sees them at each slot's end.
    std::vector<int> seen_ff, seen_hop;
    const auto keep = +[](void* v, const SlotResult& r) {
      auto& out = *static_cast<std::vector<int>*>(v);
      out.insert(out.end(), r.jammer_channels.begin(), r.jammer_channels.end());
    };
    ff.engine.set_slot_observer(keep, &seen_ff);
    hop.engine.set_slot_observer(keep, &seen_hop);
    for (int w = 0; w < 12; ++w) {
      const des::Time t0 = des::Time::from_ms(10000 * w + 500);
      for (Rig* r : {&ff, &hop}) {
        r->policy.set_channels(std::vector<int>{w % 16, (w + 3) % 16, (w + 9) % 16});
        r->engine.schedule_window(t0, nullptr, nullptr);
      }
      for (int s = 0; s < 10; ++s) {
        // Just past the slot's end, so that its SlotEnd has run.
        const des::Time end = t0 + des::Time::from_ms(100 * (s + 1)) + des::Time::from_ns(1);
        ff.kernel.run_until(end);
        hop.kernel.run_until(end);
        const SlotResult& a = ff.engine.last_slot();
        const SlotResult& b = hop.engine.last_slot();
        ASSERT_EQ(a.start, b.start);
        ASSERT_EQ(a.sub_intervals.size(), b.sub_intervals.size()) << "window " << w;
        for (std::size_t i = 0; i < 3; ++i) {
          ASSERT_EQ(a.uavs[i].rate_bps, b.uavs[i].rate_bps) << "window " << w << " slot " << s;
          ASSERT_EQ(a.uavs[i].sinr_db, b.uavs[i].sinr_db);
          ASSERT_EQ(a.uavs[i].jammed, b.uavs[i].jammed);
        }
        for (std::size_t k = 0; k < a.rssi_dbm.size(); ++k) ASSERT_EQ(a.rssi_dbm[k], b.rssi_dbm[k]);
        ASSERT_EQ(seen_ff, seen_hop) << "window " << w << " slot " << s;
      }
      ASSERT_EQ(ff.engine.last_window().uavs[0].data_bits,
                hop.engine.last_window().uavs[0].data_bits);
    }
    // Hop by hop: ~3 x 1200 hops over the 120 s against ~3 x 10 per window fast-forwarded.
    EXPECT_LT(ff.kernel.events_processed() * 5, hop.kernel.events_processed()) << dwell;
  }
}

TEST(SlotEngine, IdleSlotRssiShowsTheJammersAboveTheNoise) {
  Rig rig(jammers_at({3, 9}, {{3500, 2500}, {5500 - 3000, 2500 + 3000}}), {kEast2_5Km, kAboveGcs});
  const SlotResult& s = rig.engine.step_idle_slot();
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(s.uavs[i].channel, kNoChannel);
    EXPECT_EQ(s.uavs[i].rate_bps, 0.0);
    // 60 dBm - FSPL(1 km) = -38.46 dBm; from 3 km -48.0 dBm; noise adds 1e-9 dB.
    EXPECT_NEAR(s.rssi_dbm[i * 16 + 3], -38.46, 0.01);
    EXPECT_NEAR(s.rssi_dbm[i * 16 + 9], -48.0, 0.01);
    EXPECT_NEAR(s.rssi_dbm[i * 16 + 0], -100.0, 1e-9);
  }
}

TEST(SlotEngine, UavRssiModelHearsJammersAirToGroundAndUavsAirToAir) {
  RadioConfig c = jammers_at({3}, {{3500, 2500}});
  c.rssi_model = RssiModel::kUav;
  Rig rig(c, {kEast2_5Km, kWest2_5Km});
  const SlotResult& s = rig.step({0, 1});
  const AirToGroundParams p{};
  // UAV 0 is 1.5 km from the jammer (horizontally) and 5 km from UAV 1.
  const double jam_dbm = 60.0 - air_to_ground_loss_db(1500.0, 100.0, 2e9, p);
  const double aa_dbm = 23.0 - air_to_air_loss_db(5000.0, 2e9);
  EXPECT_NEAR(s.rssi_dbm[3], w_to_dbm(dbm_to_w(jam_dbm) + 1e-13), 1e-9);
  EXPECT_NEAR(s.rssi_dbm[1], w_to_dbm(dbm_to_w(aa_dbm) + 1e-13), 1e-9);
  EXPECT_NEAR(s.rssi_dbm[0], -100.0, 1e-9);  // its own channel
  EXPECT_GT(s.rssi_dbm[3], -100.0 + 30.0);   // a jammed channel stands 30-60 dB above noise
}

TEST(SlotEngine, FadingIsReproducibleFromTheSeed) {
  RadioConfig c = jammers_at({0, 4, 8}, {{3500, 2500}, {2500, 4000}, {1000, 1000}});
  c.jammer.fading = true;
  auto run = [&](std::uint64_t seed) {
    Rig rig(c, {kEast2_5Km, kWest2_5Km}, seed);
    std::vector<double> out;
    for (int s = 0; s < 100; ++s) out.push_back(rig.step({s % 16, (s + 4) % 16}).uavs[0].sinr_db);
    return out;
  };
  const std::vector<double> a = run(1), b = run(1), d = run(2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, d);
}

TEST(SlotEngine, ObserverSeesEverySlot) {
  Rig rig(jammers_at({0}, {{3500, 2500}}), {kEast2_5Km});
  int calls = 0;
  rig.engine.set_slot_observer([](void* c, const SlotResult&) { ++*static_cast<int*>(c); }, &calls);
  rig.policy.set_channels(std::vector<int>{3});
  rig.engine.run_slots(des::Time::zero(), 25);
  EXPECT_EQ(calls, 25);
  EXPECT_EQ(rig.engine.slots_run(), 25u);
  EXPECT_EQ(rig.kernel.now(), 2500_ms);
  int second = 0;
  const std::size_t h = rig.engine.add_slot_observer(
      [](void* c, const SlotResult&) { ++*static_cast<int*>(c); }, &second);
  rig.engine.run_slots(rig.kernel.now(), 5);
  rig.engine.remove_slot_observer(h);
  rig.engine.run_slots(rig.kernel.now(), 5);
  EXPECT_EQ(calls, 35);
  EXPECT_EQ(second, 5);
}

// Allocations the kernel may make while the clock advances (see SlotsAllocateNothing).
constexpr std::uint64_t kKernelGrowthAllowance = 16;

TEST(SlotEngine, SlotsAllocateNothing) {
  RadioConfig c = jammers_at({0, 4, 8}, {{3500, 2500}, {2500, 4000}, {1000, 1000}});
  c.jammer.fading = true;
  c.jammer.dwell_slots = 0.7;  // split slots too
  Rig rig(c, {kEast2_5Km, kWest2_5Km, kAboveGcs});
  rig.policy.set_channels(std::vector<int>{1, 1, 9});
  rig.engine.run_slots(des::Time::zero(), 100);  // warm-up
  const std::uint64_t before = test_support::allocation_count();
  rig.engine.run_slots(rig.kernel.now(), 1000);
  for (int i = 0; i < 100; ++i) rig.engine.step_slot();
  rig.engine.run_window(rig.kernel.now());
  // The des kernel's radix heap grows a bucket the first time simulated time crosses a new
  // power of two (O(log t) in all); anything per slot would add >= 1110 here.
  EXPECT_LE(test_support::allocation_count() - before, kKernelGrowthAllowance);
}

TEST(SlotEngine, NoPolicyAllocatesPerSlot) {
  for (RssiModel model : {RssiModel::kGcs, RssiModel::kUav}) {
    for (std::string_view name : channel_policy_names()) {
      RadioConfig c;
      c.rssi_model = model;
      des::Kernel kernel;
      SlotEngine engine(kernel, c, 3, des::SeedTree{4});
      auto policy = make_channel_policy(name, PolicyOptions{});
      engine.set_policy(*policy);
      engine.set_uav_positions(std::vector<UavPosition>{kEast2_5Km, kWest2_5Km, kAboveGcs});
      engine.start_jammers(des::Time::zero());
      engine.run_slots(des::Time::zero(), 50);
      const std::uint64_t before = test_support::allocation_count();
      engine.run_slots(kernel.now(), 500);
      EXPECT_LE(test_support::allocation_count() - before, kKernelGrowthAllowance) << name;
    }
  }
}

}  // namespace
}  // namespace cosearch::radio
