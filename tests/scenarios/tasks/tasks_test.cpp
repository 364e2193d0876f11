#include "scenarios/tasks/tasks.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "des/random.h"

namespace cosearch::scenarios {
namespace {

TEST(SpectrumTask, ShapesFollowTheScenario) {
  SpectrumTask t(Scenario::defaults(), 1000);
  const learning::TaskSpec s = t.spec();
  EXPECT_EQ(s.num_agents, 3);
  EXPECT_EQ(s.obs_dim, 16);    // RSSI of M channels
  EXPECT_EQ(s.state_dim, 48);  // every agent's observation (paper Eq. 39)
  EXPECT_EQ(s.num_actions, 16);
  EXPECT_EQ(s.max_steps, 1000);
}

TEST(SpectrumTask, FirstObservationIsAnIdleSlot) {
  // Nobody transmitted: only the three jammers stand above the noise floor, (dBm+100)/100 = 0
  // at the noise floor and > 0.3 (30 dB) on a jammed channel (MODEL §4).
  SpectrumTask t(Scenario::defaults(), 1000);
  t.reset(42);
  std::vector<float> obs(16);
  for (int a = 0; a < 3; ++a) {
    t.observation(a, obs);
    int hot = 0;
    for (float v : obs) {
      if (v > 0.3f) {
        ++hot;
      } else {
        EXPECT_NEAR(v, 0.0f, 1e-3f);
      }
    }
    EXPECT_GE(hot, 1);
    EXPECT_LE(hot, 3);  // jammers may share a channel
  }
}

TEST(SpectrumTask, DrawsEachEpisodesJammerCountFromTheListWhenGiven) {
  // learning.spectrum_jammer_counts = 0, 6: each episode has 0 or 6 jammers, drawn from its
  // seed; the idle first slot shows as many hot channels as jammers (at most 6, they may
  // share), and none without jammers.
  SpectrumTask t(Scenario::defaults({{"learning.spectrum_jammer_counts", "0, 6"}}), 100);
  std::set<int> seen;
  std::vector<float> obs(16);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    t.reset(seed);
    const int jammers = t.engine().config().jammer.count;
    seen.insert(jammers);
    t.observation(0, obs);
    int hot = 0;
    for (float v : obs) hot += v > 0.3f ? 1 : 0;
    if (jammers == 0) {
      EXPECT_EQ(hot, 0) << "seed " << seed;
    } else {
      EXPECT_GE(hot, 1);
      EXPECT_LE(hot, 6);
    }
    SpectrumTask again(Scenario::defaults({{"learning.spectrum_jammer_counts", "0, 6"}}), 100);
    again.reset(seed);
    EXPECT_EQ(again.engine().config().jammer.count, jammers) << "the count is the seed's";
  }
  EXPECT_EQ(seen, (std::set<int>{0, 6}));
  // Explicit positions name one per jammer: with a varying count the scenario is refused.
  EXPECT_THROW(Scenario::defaults({{"learning.spectrum_jammer_counts", "1, 2"},
                                   {"jammer.positions_m", "100,100; 200,200; 300,300"}}),
               InputError);
}

TEST(SpectrumTask, RewardIsRelativeRateLessTheSwitchPenalty) {
  SpectrumTask t(Scenario::defaults(), 1000);
  t.reset(7);
  std::vector<float> r(3);
  std::vector<int> a = {0, 5, 10};
  t.step(a, r);
  const auto& slot = t.engine().last_slot();
  for (std::size_t i = 0; i < 3; ++i) {
    // A UAV alone on an unjammed channel gets exactly its interference-free rate: reward 1.
    // The first slot has no previous channel, so no penalty.
    if (slot.uavs[i].jammed) {
      EXPECT_LT(r[i], 1e-3f);
    } else {
      EXPECT_FLOAT_EQ(r[i], 1.0f);
    }
  }
  a = {1, 5, 10};  // UAV 0 switches: (1 - 0.1) x its relative rate
  t.step(a, r);
  const auto& s2 = t.engine().last_slot();
  EXPECT_TRUE(s2.uavs[0].switched);
  if (!s2.uavs[0].jammed) {
    EXPECT_FLOAT_EQ(r[0], 0.9f);
  }
  if (!s2.uavs[1].jammed) {
    EXPECT_FLOAT_EQ(r[1], 1.0f);
  }
  // Two UAVs on one channel at different distances: both below 1.
  a = {3, 3, 12};
  t.step(a, r);
  const auto& s3 = t.engine().last_slot();
  if (!s3.uavs[0].jammed && !s3.uavs[1].jammed) {
    EXPECT_TRUE(s3.uavs[0].collided);
    EXPECT_LT(r[0] + r[1], 2.0f * 0.9f);
  }
}

TEST(SpectrumTask, TruncatesAfterTheSlotBudgetAndReportsTheGenieFraction) {
  SpectrumTask t(Scenario::defaults(), 20);
  t.reset(3);
  std::vector<float> r(3);
  std::vector<int> a = {0, 1, 2};
  learning::StepOutcome o;
  for (int k = 0; k < 20; ++k) {
    o = t.step(a, r);
    EXPECT_FALSE(o.terminated);
    EXPECT_EQ(o.truncated, k == 19);
  }
  std::vector<learning::Metric> m;
  t.episode_metrics(m);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m[0].name, "genie_fraction");
  // Fixed channels against 3 jammers sweeping 16 channels: each UAV is jammed in about
  // 3/16 of the slots, so the fraction is near 1 - 3/16 = 0.81.
  EXPECT_GT(m[0].value, 0.6);
  EXPECT_LT(m[0].value, 0.95);
}

// The hot channels (> 30 dB above the noise floor) of agent 0's observation.
std::vector<int> hot_channels(const SpectrumTask& t) {
  std::vector<float> obs(16);
  t.observation(0, obs);
  std::vector<int> hot;
  for (int m = 0; m < 16; ++m) {
    if (obs[static_cast<std::size_t>(m)] > 0.3f) hot.push_back(m);
  }
  return hot;
}

TEST(SpectrumTask, PlaysTheCoSimulationsWindowsWithASensingSlot) {
  // Jammers start on 0, 5, 10 and sweep up one channel per 100 ms slot from the episode's
  // start. Window 0: the sensing slot [0, 0.1 s) shows 0, 5, 10; upload slots [0.1, 1.1 s).
  // Window 1 opens one cycle later, 10 s: its sensing slot [10, 10.1 s) is 100 hops on,
  // 100 mod 16 = 4: channels 4, 9, 14; its first upload slot starts at 10.1 s. The same with
  // the jammers hopping as events in between.
  for (const char* ff : {"true", "false"}) {
    SpectrumTask t(Scenario::defaults({{"jammer.phase", "explicit"},
                                       {"jammer.start_channels", "0, 5, 10"},
                                       {"jammer.fast_forward", ff}}),
                   30);
    t.reset(5);
    EXPECT_EQ(hot_channels(t), (std::vector<int>{0, 5, 10}));
    std::vector<float> r(3);
    const std::vector<int> a = {1, 6, 11};  // always jammed one slot behind the sweep, never at
    for (int k = 0; k < 9; ++k) t.step(a, r);
    EXPECT_EQ(t.engine().last_slot().start, des::Time::from_ms(900));  // upload slot 9 of 10
    t.step(a, r);  // the window's last slot; then the next window's sensing slot has run
    EXPECT_EQ(t.engine().last_slot().start, des::Time::from_ms(10000));
    EXPECT_TRUE(t.engine().last_slot().listen_only);
    EXPECT_EQ(hot_channels(t), (std::vector<int>{4, 9, 14})) << ff;
    t.step(a, r);
    EXPECT_EQ(t.engine().last_slot().start, des::Time::from_ms(10100));
    EXPECT_FALSE(t.engine().last_slot().uavs[0].switched);  // nothing sent while sensing
  }
}

TEST(SpectrumTask, ContiguousSlotsWithoutWindows) {
  // learning.spectrum_windows = false: the paper's 1000 back-to-back slots; after the idle
  // first slot and 10 upload slots the 11th starts at 1.1 s and sees the 10th's RSSI.
  SpectrumTask t(Scenario::defaults({{"learning.spectrum_windows", "false"}}), 30);
  t.reset(5);
  std::vector<float> r(3);
  const std::vector<int> a = {1, 6, 11};
  for (int k = 0; k < 11; ++k) t.step(a, r);
  EXPECT_EQ(t.engine().last_slot().start, des::Time::from_ms(1100));
}

TEST(SpectrumTask, ResetWithTheSameSeedReplaysTheEpisode) {
  SpectrumTask t(Scenario::defaults(), 50);
  auto roll = [&](std::uint64_t seed) {
    t.reset(seed);
    std::vector<float> r(3), all;
    des::Rng rng(1);
    for (int k = 0; k < 50; ++k) {
      std::vector<int> a = {int(rng.uniform_int(16)), int(rng.uniform_int(16)), int(rng.uniform_int(16))};
      t.step(a, r);
      all.insert(all.end(), r.begin(), r.end());
    }
    return all;
  };
  EXPECT_EQ(roll(9), roll(9));
  EXPECT_NE(roll(9), roll(10));
}

TEST(SearchTask, ShapesMasksAndSharedReward) {
  SearchTask t(Scenario::defaults({{"learning.search_obs", "map"}}));  // the paper's layout
  const learning::TaskSpec s = t.spec();
  EXPECT_EQ(s.num_agents, 3);
  EXPECT_EQ(s.obs_dim, 625 + 2 + 8);
  EXPECT_EQ(s.state_dim, 625 + 3 * 10);
  EXPECT_EQ(s.num_actions, 9);
  EXPECT_EQ(s.obs_map, (learning::MapShape{25, 25, 1}));
  t.reset(5);
  // At the start every in-grid heading is allowed: from (0,0) that is E, NE, N; hover is not.
  std::vector<std::uint8_t> mask(9);
  t.action_mask(0, mask);
  EXPECT_EQ(mask, (std::vector<std::uint8_t>{1, 1, 1, 0, 0, 0, 0, 0, 0}));
  std::vector<float> obs(static_cast<std::size_t>(s.obs_dim));
  t.observation(1, obs);
  EXPECT_FLOAT_EQ(obs[625], 12.0f / 25.0f);  // UAV 1 starts at (12, 0)
  EXPECT_FLOAT_EQ(obs[626], 0.0f);
  EXPECT_FLOAT_EQ(obs[627 + 2], 1.0f);  // heading north
}

TEST(SearchTask, EgoObservationCentresTwoWindowsOfTheWorkLeftOnTheUav) {
  // 5 x 5 grid of resolved filler cells at eta_0 (Q = ln 19, u = 1/19: shown as 0) with two
  // unresolved cells, shown as 0.5 + u / 2: (3, 2) at Q = 0 (u = 1, shown 1) and (1, 2) at
  // Q = 2 (shown 0.5 + e^-2 / 2 = 0.567668). The UAV at (1, 1): the window centre is (2, 2),
  // so (3, 2) sits at offset (+2, +1), fine window (row 3, col 4), and (1, 2) at (0, +1),
  // (row 3, col 2). The coarse block at twice offset (dx, dy) covers x 1 + 2dx .. 2 + 2dx:
  // (3, 2) falls in the block of (1, 0), window (row 2, col 3), a mean of 1/4; (1, 2) in the
  // block of (0, 0), window (row 2, col 2), 0.567668 / 4 = 0.141917.
  const mission::Grid g{5, 5};
  const mission::TpmModel model = mission::make_tpm_model({}, {});  // eta_0 0.05, eta_1 0.95
  mission::Tpm ltpm;
  ltpm.q.assign(25, std::log(19.0));
  ltpm.q[static_cast<std::size_t>(g.index({3, 2}))] = 0.0;
  ltpm.q[static_cast<std::size_t>(g.index({1, 2}))] = 2.0;
  mission::UavState uav;
  uav.cell = {1, 1};
  uav.last_heading = 5;
  EXPECT_EQ(SearchTask::observation_map(g, {SearchObs::kEgo}), (learning::MapShape{5, 5, 2}));
  ASSERT_EQ(SearchTask::observation_size(g, {SearchObs::kEgo}), 50 + 2 + 8);
  std::vector<float> obs(60, -1.0f);
  SearchTask::write_observation(g, model, ltpm, std::span(&uav, 1), 0, {SearchObs::kEgo}, obs);
  const auto fine = [](int row, int col) {
    return row == 3 && col == 4 ? 1.0f : row == 3 && col == 2 ? 0.567668f : 0.0f;
  };
  const auto coarse = [](int row, int col) {
    return row == 2 && col == 3 ? 0.25f : row == 2 && col == 2 ? 0.141917f : 0.0f;
  };
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 5; ++col) {
      const auto k = static_cast<std::size_t>(row * 5 + col) * 2;
      EXPECT_NEAR(obs[k], fine(row, col), 1e-6f) << row << "," << col;
      EXPECT_NEAR(obs[k + 1], coarse(row, col), 1e-6f) << row << "," << col;
    }
  }
  EXPECT_FLOAT_EQ(obs[50], 1.0f / 5.0f);
  EXPECT_FLOAT_EQ(obs[51], 1.0f / 5.0f);
  for (int d = 0; d < 8; ++d) EXPECT_EQ(obs[52 + static_cast<std::size_t>(d)], d == 5 ? 1.0f : 0.0f);
  // The map layout of the same UAV: p = 1/2 at the Q = 0 cell, the heading after the map.
  ASSERT_EQ(SearchTask::observation_size(g, {SearchObs::kMap}), 25 + 2 + 8);
  SearchTask::write_observation(g, model, ltpm, std::span(&uav, 1), 0, {SearchObs::kMap}, obs);
  EXPECT_FLOAT_EQ(obs[static_cast<std::size_t>(g.index({3, 2}))], 0.5f);
  EXPECT_FLOAT_EQ(obs[25], 1.0f / 5.0f);
  EXPECT_EQ(obs[27 + 5], 1.0f);
}

TEST(SearchTask, EgoViewWithTeammatesMarksTheirCells) {
  // Three UAVs on a 5 x 5 grid, the observer at (1, 1): window centre (2, 2). Teammate A at
  // (3, 2) sits at offset (+2, +1): fine window (row 3, col 4); its coarse block is offset
  // (floor(2/2), floor(1/2)) = (1, 0), window (row 2, col 3), worth 1/4. Teammate B at (0, 4)
  // sits at (-1, +3): row 2 + 3 = 5 is outside the fine window; coarse block
  // (floor(-1/2), floor(3/2)) = (-1, 1), window (row 3, col 1), covering x -1..0, y 3..4.
  const mission::Grid g{5, 5};
  const mission::TpmModel model = mission::make_tpm_model({}, {});
  mission::Tpm ltpm;
  ltpm.q.assign(25, std::log(19.0));  // all resolved: the map channels are 0
  std::vector<mission::UavState> uavs(3);
  uavs[0].cell = {3, 2};
  uavs[1].cell = {1, 1};
  uavs[2].cell = {0, 4};
  const SearchObsLayout layout{SearchObs::kEgo, true};
  EXPECT_EQ(SearchTask::observation_map(g, layout), (learning::MapShape{5, 5, 4}));
  ASSERT_EQ(SearchTask::observation_size(g, layout), 100 + 2 + 8);
  std::vector<float> obs(110, -1.0f);
  SearchTask::write_observation(g, model, ltpm, uavs, 1, layout, obs);
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 5; ++col) {
      const auto k = static_cast<std::size_t>(row * 5 + col) * 4;
      EXPECT_EQ(obs[k], 0.0f);
      EXPECT_EQ(obs[k + 1], 0.0f);
      EXPECT_EQ(obs[k + 2], row == 3 && col == 4 ? 1.0f : 0.0f) << row << "," << col;
      EXPECT_EQ(obs[k + 3], (row == 2 && col == 3) || (row == 3 && col == 1) ? 0.25f : 0.0f)
          << row << "," << col;
    }
  }
  EXPECT_FLOAT_EQ(obs[100], 1.0f / 5.0f);  // the observer's own cell follows the map
  // A checkpoint's map tells its layout back: 1 map, 2 ego, 4 ego with teammates, 6 with
  // their headings too.
  EXPECT_EQ(SearchTask::layout_of(4), layout);
  EXPECT_EQ(SearchTask::layout_of(6), (SearchObsLayout{SearchObs::kEgo, true, true}));
  EXPECT_EQ(SearchTask::layout_of(2), (SearchObsLayout{SearchObs::kEgo, false}));
  EXPECT_EQ(SearchTask::layout_of(1), (SearchObsLayout{SearchObs::kMap, false}));
  EXPECT_FALSE(SearchTask::layout_of(3));
}

TEST(SearchTask, EgoViewWithTeammateHeadingsMarksWhereTheyGoNext) {
  // The grid and UAVs of EgoViewWithTeammatesMarksTheirCells, the observer at (1, 1). Teammate
  // A at (3, 2) last flew SW (5): it reaches (2, 1) next, offset (+1, 0): fine window (row 2,
  // col 3), coarse block (floor(1/2), 0) = (0, 0), window (row 2, col 2). Teammate B at (0, 4)
  // last flew N (2): (0, 5) is outside the area, so it marks nothing. Channels 2 and 3 still
  // mark the cells themselves.
  const mission::Grid g{5, 5};
  const mission::TpmModel model = mission::make_tpm_model({}, {});
  mission::Tpm ltpm;
  ltpm.q.assign(25, std::log(19.0));
  std::vector<mission::UavState> uavs(3);
  uavs[0].cell = {3, 2};
  uavs[0].last_heading = 5;
  uavs[1].cell = {1, 1};
  uavs[1].last_heading = 0;  // the observer's own heading marks nothing here
  uavs[2].cell = {0, 4};
  uavs[2].last_heading = 2;
  const SearchObsLayout layout{SearchObs::kEgo, true, true};
  EXPECT_EQ(SearchTask::observation_map(g, layout), (learning::MapShape{5, 5, 6}));
  ASSERT_EQ(SearchTask::observation_size(g, layout), 150 + 2 + 8);
  std::vector<float> obs(160, -1.0f);
  SearchTask::write_observation(g, model, ltpm, uavs, 1, layout, obs);
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 5; ++col) {
      const auto k = static_cast<std::size_t>(row * 5 + col) * 6;
      EXPECT_EQ(obs[k + 2], row == 3 && col == 4 ? 1.0f : 0.0f) << row << "," << col;
      EXPECT_EQ(obs[k + 3], (row == 2 && col == 3) || (row == 3 && col == 1) ? 0.25f : 0.0f)
          << row << "," << col;
      EXPECT_EQ(obs[k + 4], row == 2 && col == 3 ? 1.0f : 0.0f) << row << "," << col;
      EXPECT_EQ(obs[k + 5], row == 2 && col == 2 ? 0.25f : 0.0f) << row << "," << col;
    }
  }
  EXPECT_FLOAT_EQ(obs[150], 1.0f / 5.0f);
  EXPECT_EQ(obs[152], 1.0f);  // the observer's heading one-hot: east
}

TEST(SearchTask, ShapingPotentialIsTheMeanDistanceToTheWorkLeft) {
  // 5 x 5 grid, every cell resolved absent (Q = -5: p = 0.0067 <= eta_0 = 0.05) but (4, 4)
  // (Q = 0: p = 1/2). UAVs at (0, 0) and (3, 1): Chebyshev distances max(4, 4) = 4 and
  // max(1, 3) = 3, mean 3.5, over the side 5 = 0.7; coef 2 gives Phi = -1.4.
  const mission::Grid g{5, 5};
  const mission::TpmModel model = mission::make_tpm_model({}, {});
  mission::Tpm gtpm;
  gtpm.q.assign(25, -5.0);
  gtpm.q[static_cast<std::size_t>(g.index({4, 4}))] = 0.0;
  std::vector<mission::UavState> uavs(2);
  uavs[0].cell = {0, 0};
  uavs[1].cell = {3, 1};
  EXPECT_DOUBLE_EQ(SearchTask::shaping_potential(g, model, gtpm, uavs, 2.0), -1.4);
  EXPECT_EQ(SearchTask::shaping_potential(g, model, gtpm, uavs, 0.0), 0.0);  // off
  gtpm.q[static_cast<std::size_t>(g.index({4, 4}))] = -5.0;  // nothing left: Phi(terminal) = 0
  EXPECT_EQ(SearchTask::shaping_potential(g, model, gtpm, uavs, 2.0), 0.0);
}

TEST(SearchTask, EgoSpecIsTheDefault) {
  SearchTask t(Scenario::defaults());
  const learning::TaskSpec s = t.spec();
  EXPECT_EQ(s.obs_dim, 2 * 625 + 2 + 8);
  EXPECT_EQ(s.obs_map, (learning::MapShape{25, 25, 2}));
  EXPECT_EQ(s.state_map, (learning::MapShape{25, 25, 6}));  // every UAV's ego view
  EXPECT_EQ(s.state_dim, 6 * 625 + 3 * 10);
  t.reset(5);
  std::vector<float> obs(static_cast<std::size_t>(s.obs_dim));
  t.observation(0, obs);
  // UAV 0 at (0, 0): the window's left columns and bottom rows lie outside the area.
  EXPECT_EQ(obs[0], 0.0f);
  EXPECT_FLOAT_EQ(obs[1250], 0.0f);  // x / N_x
}

TEST(SearchTask, EgoStateStacksEveryUavsViewOfTheFusedMap) {
  // With perfect uploads every LTPM equals the GTPM after the broadcast, so channels 2i and
  // 2i + 1 of the state are UAV i's observation, and the poses follow the map.
  SearchTask t(Scenario::defaults());
  const learning::TaskSpec s = t.spec();
  t.reset(5);
  std::vector<float> r(3);
  t.step(std::vector<int>{1, 2, 3}, r);
  std::vector<float> state(static_cast<std::size_t>(s.state_dim));
  t.state(state);
  std::vector<float> obs(static_cast<std::size_t>(s.obs_dim));
  int nonzero = 0;
  for (int i = 0; i < 3; ++i) {
    t.observation(i, obs);
    for (std::size_t k = 0; k < 625; ++k) {
      ASSERT_EQ(state[k * 6 + 2 * static_cast<std::size_t>(i)], obs[2 * k]) << i << " " << k;
      ASSERT_EQ(state[k * 6 + 2 * static_cast<std::size_t>(i) + 1], obs[2 * k + 1]) << i << " " << k;
      nonzero += obs[2 * k] > 0;
    }
    for (std::size_t k = 0; k < 10; ++k) {
      EXPECT_EQ(state[3750 + 10 * static_cast<std::size_t>(i) + k], obs[1250 + k]) << i << " " << k;
    }
  }
  EXPECT_GT(nonzero, 100);  // the blobs show: about 135 unresolved cells, seen three times
}

TEST(SearchTask, RandomMaskedActionsEndTheEpisodeWithTheRightFlag) {
  Scenario sc = Scenario::defaults({{"run.max_cycles", "40"}, {"learning.search_time_cost", "0"}});
  SearchTask t(sc);
  t.reset(11);
  des::Rng rng(2);
  std::vector<std::uint8_t> mask(9);
  std::vector<float> r(3);
  std::vector<int> a(3);
  learning::StepOutcome o;
  int steps = 0;
  double total = 0;
  do {
    for (int i = 0; i < 3; ++i) {
      t.action_mask(i, mask);
      std::vector<int> allowed;
      for (int k = 0; k < 9; ++k) if (mask[static_cast<std::size_t>(k)]) allowed.push_back(k);
      a[static_cast<std::size_t>(i)] = allowed[rng.uniform_int(allowed.size())];
    }
    o = t.step(a, r);
    EXPECT_EQ(r[0], r[1]);  // the reward is shared
    total += r[0];
    ++steps;
  } while (!o.done() && steps < 100);
  // A random walk does not finish the paper's search in 40 cycles (MODEL §6: ~290).
  EXPECT_TRUE(o.truncated);
  EXPECT_FALSE(o.terminated);
  EXPECT_GT(total, 0.0);
  std::vector<learning::Metric> m;
  t.episode_metrics(m);
  EXPECT_EQ(m[0].name, "cycles");
  EXPECT_EQ(m[0].value, 40.0);
}

TEST(SearchTask, ReferenceActionsPlayTheGreedyHeuristicsEpisode) {
  // Stepping the task with its reference actions (the imitation teacher) plays the episode
  // that the greedy heuristic plays in the mission on the same seed: the same cycles and the
  // same targets found.
  const Scenario sc = Scenario::defaults({{"run.max_cycles", "200"}});
  for (std::uint64_t seed : {5u, 6u}) {
    SearchTask t(sc);
    t.reset(seed);
    std::vector<int> a(3);
    std::vector<float> r(3);
    learning::StepOutcome o;
    do {
      ASSERT_TRUE(t.reference_actions(a));
      o = t.step(a, r);
    } while (!o.done());
    const mission::EpisodeSummary played = t.mission().summary();

    des::Kernel kernel(1024);
    mission::PerfectUploadLink link;
    auto greedy = mission::make_search_policy("greedy");
    mission::SearchMission m(kernel, sc.mission, link, *greedy);
    m.start_episode(des::SeedTree(seed));
    const mission::EpisodeSummary ref = m.run_episode();
    ASSERT_TRUE(ref.cycles_to_completion.has_value()) << seed;
    EXPECT_EQ(played.cycles_to_completion, ref.cycles_to_completion) << seed;
    EXPECT_EQ(played.targets_found, ref.targets_found) << seed;
    EXPECT_TRUE(o.terminated);
  }
}

TEST(SearchTask, AnchorActionsPlayTheAnchorTeachersEpisode) {
  // learning.anchor_teacher = tour: stepping with the anchor's labels plays tour's episode in
  // the mission, while reference_actions() stays the imitation teacher's (greedy). Unset, the
  // anchor's labels are the imitation teacher's.
  const Scenario sc =
      Scenario::defaults({{"run.max_cycles", "200"}, {"learning.anchor_teacher", "tour"}});
  const Scenario plain = Scenario::defaults({{"run.max_cycles", "200"}});
  const auto mission_cycles = [&](const char* policy, std::uint64_t seed) {
    des::Kernel kernel(1024);
    mission::PerfectUploadLink link;
    auto p = mission::make_search_policy(policy);
    mission::SearchMission m(kernel, sc.mission, link, *p);
    m.start_episode(des::SeedTree(seed));
    return m.run_episode().cycles_to_completion;
  };
  for (std::uint64_t seed : {5u, 6u}) {
    SearchTask t(sc), g(plain);
    t.reset(seed);
    g.reset(seed);
    std::vector<int> a(3), b(3), ref(3), plain_anchor(3);
    std::vector<float> r(3);
    ASSERT_TRUE(t.reference_actions(ref));
    ASSERT_TRUE(g.reference_actions(b));
    EXPECT_EQ(ref, b) << seed;  // the imitation teacher is still greedy
    ASSERT_TRUE(g.anchor_actions(plain_anchor));
    EXPECT_EQ(plain_anchor, b) << seed;  // unset: the imitation teacher's labels
    learning::StepOutcome o;
    do {
      ASSERT_TRUE(t.anchor_actions(a));
      o = t.step(a, r);
    } while (!o.done());
    const auto tour = mission_cycles("tour", seed);
    ASSERT_TRUE(tour.has_value()) << seed;
    EXPECT_EQ(t.mission().summary().cycles_to_completion, tour) << seed;
    EXPECT_NE(tour, mission_cycles("greedy", seed)) << seed;  // so the test tells them apart
  }
}

TEST(SearchTask, TimeCostIsSubtractedFromEveryCycle) {
  // The same episode (seed, actions) with and without the cost: each reward drops by it.
  auto rewards = [](const char* cost) {
    SearchTask t(Scenario::defaults({{"learning.search_time_cost", cost}}));
    t.reset(3);
    std::vector<float> r(3), all;
    for (int k = 0; k < 5; ++k) {
      t.step(std::vector<int>{2, 2, 2}, r);  // north, allowed from every start cell
      all.push_back(r[0]);
    }
    return all;
  };
  const std::vector<float> free = rewards("0"), taxed = rewards("0.25");
  ASSERT_EQ(free.size(), taxed.size());
  for (std::size_t k = 0; k < free.size(); ++k) EXPECT_FLOAT_EQ(taxed[k], free[k] - 0.25f) << k;
}

}  // namespace
}  // namespace cosearch::scenarios
