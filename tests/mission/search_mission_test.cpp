#include "mission/search_mission.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mission/bounds.h"
#include "mission/policy.h"

namespace cosearch::mission {
namespace {
using namespace des::literals;

// A policy that ignores the maps: straight on when allowed, else the first allowed in the
// preference order (left before right). Readings then depend only on the seed.
class MapBlindPolicy final : public SearchPolicy {
 public:
  void choose(const SearchView& v, std::span<Action> out) override {
    static constexpr int kTurns[8] = {0, 1, -1, 2, -2, 3, -3, 4};
    for (std::size_t i = 0; i < v.uavs.size(); ++i) {
      out[i] = kHover;
      for (int t : kTurns) {
        const auto d = static_cast<Action>((v.uavs[i].last_heading + t + 8) % 8);
        if (v.masks[i].allows(d)) {
          out[i] = d;
          break;
        }
      }
    }
  }
};

struct Stamp {
  std::string name;
  des::Time time;
};

TEST(SearchMission, StagesRunAtTheirOffsetsInsideTheCycle) {
  des::Kernel kernel;
  PerfectUploadLink link;
  MapBlindPolicy policy;
  SearchMission m(kernel, MissionConfig{}, link, policy);
  std::vector<Stamp> seen;
  std::pair<des::Kernel*, std::vector<Stamp>*> sink{&kernel, &seen};
  kernel.add_observer(
      [](void* ctx, const des::EventInfo& e) {
        auto* s = static_cast<std::pair<des::Kernel*, std::vector<Stamp>*>*>(ctx);
        s->second->push_back({s->first->type_name(e.type), e.time});
      },
      &sink);
  m.start_episode(des::SeedTree{1});
  m.run_cycle();
  m.run_cycle();
  // Defaults: T1 at 0, T2 at 0.5 s, T3 at 2 s, T4 at 2.5 s, decide at 3 s; next T1 at 10 s.
  const std::vector<std::pair<std::string, des::Time>> expected = {
      {"mission.sense", 0_s},         {"mission.upload", 500_ms}, {"mission.fuse", 2_s},
      {"mission.broadcast", 2500_ms}, {"mission.decide", 3_s},    {"mission.sense", 10_s},
      {"mission.upload", 10500_ms},   {"mission.fuse", 12_s},     {"mission.broadcast", 12500_ms}};
  ASSERT_EQ(seen.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(seen[k].name, expected[k].first) << k;
    EXPECT_EQ(seen[k].time, expected[k].second) << k;
  }
  EXPECT_EQ(m.next_cycle(), 2u);
  EXPECT_EQ(kernel.now(), 13_s);  // stopped at the decision instant of cycle 1
}

TEST(SearchMission, ExternalActionsMoveTheUavsOneCell) {
  des::Kernel kernel;
  PerfectUploadLink link;
  ExternalSearchPolicy ext;
  SearchMission m(kernel, MissionConfig{}, link, ext);
  m.start_episode(des::SeedTree{3});
  EXPECT_EQ(m.masks()[0].bits, 0b111);  // at (0,0), episode start: E, NE, N
  ASSERT_TRUE(m.run_cycle());           // cycle 0 sensed at the start cells
  EXPECT_EQ(m.last_result().cycle, 0u);
  EXPECT_EQ(m.uavs()[1].cell, (Cell{12, 0}));
  const std::array<Action, 3> north_east = {1, 2, 3};
  ext.set_actions(north_east);
  ASSERT_TRUE(m.run_cycle());
  EXPECT_EQ(m.uavs()[0].cell, (Cell{1, 1}));
  EXPECT_EQ(m.uavs()[1].cell, (Cell{12, 1}));
  EXPECT_EQ(m.uavs()[2].cell, (Cell{23, 1}));
  EXPECT_EQ(m.last_result().cycle, 1u);
  EXPECT_EQ(m.last_result().uavs[2].last_heading, 3);
  // UAV 0 now heads NE: S (6) is more than 45 degrees away, so it is refused.
  const std::array<Action, 3> bad = {6, 2, 2};
  ext.set_actions(bad);
  EXPECT_THROW(m.run_cycle(), std::logic_error);
}

TEST(SearchMission, RewardIsTheDropInTotalUncertainty) {
  des::Kernel kernel;
  PerfectUploadLink link;
  auto greedy = make_search_policy("greedy");
  SearchMission m(kernel, MissionConfig{}, link, *greedy);
  m.start_episode(des::SeedTree{5});
  const double u0 = total_uncertainty(m.gtpm(), m.model());
  double sum = 0.0;
  double last_coverage = m.last_result().coverage;
  while (m.run_cycle() || m.done()) {
    sum += m.last_result().uncertainty_drop;
    EXPECT_GE(m.last_result().coverage, last_coverage);  // frozen cells: coverage never falls
    last_coverage = m.last_result().coverage;
    if (m.done()) break;
  }
  EXPECT_NEAR(sum, u0 - total_uncertainty(m.gtpm(), m.model()), 1e-9);
  EXPECT_NEAR(m.last_result().total_uncertainty, total_uncertainty(m.gtpm(), m.model()), 1e-9);
  EXPECT_EQ(m.last_result().resolved_cells, resolved_cells(m.gtpm(), m.model()));
  const TargetTally t = tally_targets(m.gtpm(), m.layout(), m.model());
  EXPECT_EQ(m.summary().targets_found, t.found);
  EXPECT_EQ(m.summary().false_alarms, t.false_alarms);
  EXPECT_EQ(m.summary().targets_found + m.summary().targets_wrongly_cleared, 15);
}

// Runs `cycles` cycles with a map-blind policy, unfrozen maps and a wide clamp, so that every
// reading is the same whatever the uploads did, and returns the GTPM.
std::vector<double> blind_run(UploadLink& link, bool retain, int cycles) {
  des::Kernel kernel;
  MapBlindPolicy policy;
  MissionConfig cfg;
  cfg.tpm.freeze_resolved = false;
  cfg.tpm.q_clamp = 1000.0;
  cfg.tpm.retain_unsent_updates = retain;
  SearchMission m(kernel, cfg, link, policy);
  m.start_episode(des::SeedTree{11});
  for (int k = 0; k < cycles; ++k) m.run_cycle();
  return m.gtpm().q;
}

TEST(SearchMission, RetainUnsentUpdatesLosesNothing) {
  // UAV 1 fails in cycles 0, 2 and succeeds in 1, 3: after cycle 3 every increment has been
  // delivered, so the GTPM equals the perfect link's (to summation order).
  PerfectUploadLink perfect;
  ScriptedUploadLink flaky({{1, 0, 1}, {1, 1, 1}});
  const auto ref = blind_run(perfect, false, 4);
  const auto kept = blind_run(flaky, true, 4);
  ScriptedUploadLink flaky2({{1, 0, 1}, {1, 1, 1}});
  const auto lost = blind_run(flaky2, false, 4);
  double diff_kept = 0.0, diff_lost = 0.0;
  for (std::size_t c = 0; c < ref.size(); ++c) {
    diff_kept = std::max(diff_kept, std::fabs(ref[c] - kept[c]));
    diff_lost = std::max(diff_lost, std::fabs(ref[c] - lost[c]));
  }
  EXPECT_LT(diff_kept, 1e-9);
  EXPECT_GT(diff_lost, 2.0);  // at least one reading (ln 9) of UAV 1 went missing
}

TEST(SearchMission, FailedUploadLeavesItsCellsOutOfTheGtpm) {
  // UAV 2 always fails: its start footprint around (24,0) holds only filler and target
  // blobs it alone sees; whatever it reads there never reaches the GTPM.
  des::Kernel kernel;
  ScriptedUploadLink link({{1, 1, 0}});
  MapBlindPolicy policy;
  SearchMission m(kernel, MissionConfig{}, link, policy);
  m.start_episode(des::SeedTree{2});
  m.run_cycle();
  EXPECT_EQ(m.last_result().mu[2], 0);
  for (int y = 0; y <= 1; ++y) {
    for (int x = 23; x <= 24; ++x) {
      const auto c = static_cast<std::size_t>(m.grid().index({x, y}));
      EXPECT_EQ(m.gtpm().q[c], m.initial_map().q[c]);
      EXPECT_EQ(m.ltpms()[2].q[c], m.gtpm().q[c]);  // the broadcast replaced UAV 2's LTPM
    }
  }
}

TEST(SearchMission, CycleLimitTruncates) {
  des::Kernel kernel;
  PerfectUploadLink link;
  MapBlindPolicy policy;
  MissionConfig cfg;
  cfg.max_cycles = 3;
  SearchMission m(kernel, cfg, link, policy);
  m.start_episode(des::SeedTree{1});
  const EpisodeSummary s = m.run_episode();
  EXPECT_TRUE(s.truncated);
  EXPECT_EQ(s.cycles, 3u);
  EXPECT_FALSE(s.cycles_to_completion.has_value());
  EXPECT_NEAR(s.initial_coverage, 0.784, 0.0016 + 1e-12);  // 135 (or 136) of 625 unresolved
}

TEST(SearchMission, SameSeedSameEpisodeOtherSeedAnother) {
  auto run = [](std::uint64_t seed) {
    des::Kernel kernel;
    PerfectUploadLink link;
    auto greedy = make_search_policy("greedy");
    SearchMission m(kernel, MissionConfig{}, link, *greedy);
    m.start_episode(des::SeedTree{seed});
    const EpisodeSummary s = m.run_episode();
    return std::make_pair(s.cycles, m.gtpm().q);
  };
  EXPECT_EQ(run(4), run(4));
  EXPECT_NE(run(4).second, run(5).second);
}

TEST(SearchMission, LayoutSeedFixesTheTargetsButNotTheReadings) {
  auto run = [](std::uint64_t seed, std::optional<std::uint64_t> layout_seed) {
    des::Kernel kernel;
    PerfectUploadLink link;
    auto greedy = make_search_policy("greedy");
    MissionConfig cfg;
    cfg.tpm.layout_seed = layout_seed;
    SearchMission m(kernel, cfg, link, *greedy);
    m.start_episode(des::SeedTree{seed});
    std::vector<Cell> targets = m.layout().targets;
    m.run_episode();
    return std::make_pair(targets, m.gtpm().q);
  };
  // Without it each episode seed draws its own layout; with it every episode searches the
  // layout that an episode of seed 7 would, under its own sensor readings.
  EXPECT_NE(run(4, std::nullopt).first, run(5, std::nullopt).first);
  EXPECT_EQ(run(4, 7).first, run(7, std::nullopt).first);
  EXPECT_EQ(run(5, 7).first, run(7, std::nullopt).first);
  EXPECT_NE(run(4, 7).second, run(5, 7).second);
}

TEST(SearchMission, NoiselessReadingsFindEveryTargetAndClearNoneWrongly) {
  auto run = [](bool noiseless, std::uint64_t seed) {
    des::Kernel kernel;
    PerfectUploadLink link;
    auto greedy = make_search_policy("greedy");
    MissionConfig cfg;
    cfg.sensor.noiseless = noiseless;
    SearchMission m(kernel, cfg, link, *greedy);
    m.start_episode(des::SeedTree{seed}.child("episode", seed));
    return m.run_episode();
  };
  int wrongly_with_noise = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const EpisodeSummary s = run(true, seed);
    ASSERT_TRUE(s.cycles_to_completion.has_value()) << "seed " << seed;
    EXPECT_EQ(s.targets_found, 15) << "seed " << seed;
    EXPECT_EQ(s.targets_wrongly_cleared, 0) << "seed " << seed;
    // Every target cell now takes its three hits: the confirmation floor of MODEL §6 holds.
    EXPECT_GE(*s.cycles_to_completion, 15u);
    wrongly_with_noise += run(false, seed).targets_wrongly_cleared;
  }
  // With the noise a miss clears about 11% of the targets (MODEL §3.8), about 8 of these 75.
  EXPECT_GT(wrongly_with_noise, 0);
}

// Greedy, lawnmower, spiral and tour finish the paper scenario with perfect collaboration.
class PolicyCompletes : public ::testing::TestWithParam<const char*> {};

TEST_P(PolicyCompletes, PaperScenarioReachesFullCoverageWithinTheLimit) {
  des::Kernel kernel;
  PerfectUploadLink link;
  auto policy = make_search_policy(GetParam());
  SearchMission m(kernel, MissionConfig{}, link, *policy);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    m.start_episode(des::SeedTree{seed}.child("episode", seed));
    const EpisodeSummary s = m.run_episode();
    ASSERT_TRUE(s.cycles_to_completion.has_value()) << GetParam() << " seed " << seed;
    EXPECT_EQ(s.final_coverage, 1.0);
    EXPECT_LT(*s.cycles_to_completion, 500u);
    // Cannot beat the 15-cycle confirmation floor of MODEL §6 unless a target is wrongly
    // cleared by a miss (which takes one look instead of three).
    if (s.targets_wrongly_cleared == 0) {
      EXPECT_GE(*s.cycles_to_completion, 15u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Classical, PolicyCompletes,
                         ::testing::Values("greedy", "lawnmower", "spiral", "tour", "oracle-tour"));

TEST(SearchPolicyFactory, UnknownNameIsAnInputError) {
  EXPECT_THROW(make_search_policy("random-walk"), InputError);
  EXPECT_EQ(search_policy_names().size(), 6u);
  EXPECT_THROW(make_rollout_policy(RolloutSettings{.samples = 0}), std::invalid_argument);
  EXPECT_THROW(make_rollout_policy(RolloutSettings{.margin = -1.0}), std::invalid_argument);
}

// One episode's cycles and final map under `policy`, paper scenario, perfect collaboration.
std::pair<std::uint64_t, std::vector<double>> play(SearchPolicy& policy, std::uint64_t seed) {
  des::Kernel kernel;
  PerfectUploadLink link;
  SearchMission m(kernel, MissionConfig{}, link, policy);
  m.start_episode(des::SeedTree{seed}.child("episode", seed));
  const EpisodeSummary s = m.run_episode();
  return {s.cycles, m.gtpm().q};
}

TEST(Rollout, WithAMarginNoActionCanBeatItPlaysGreedy) {
  // Greedy's own action is replaced only by one that saves more than `margin` cycles, and no
  // action saves 10^9: every decision, hence the whole episode and its readings, is greedy's.
  for (std::uint64_t seed : {1, 2}) {
    auto greedy = make_search_policy("greedy");
    auto rollout = make_rollout_policy(RolloutSettings{.samples = 2, .margin = 1e9});
    EXPECT_EQ(play(*rollout, seed), play(*greedy, seed)) << "seed " << seed;
  }
}

TEST(Rollout, FinishesSoonerThanGreedyOnTheSameLayouts) {
  // Episodes 1-6 of the paper scenario, the same layouts for both: greedy takes 324 cycles in
  // all, the rollout with 16 samples per action 277, 14 % fewer (on the 100 held-out layouts
  // of MODEL §5.5, with the default 64 samples, 43.9 cycles against greedy's 50.7).
  auto greedy = make_search_policy("greedy");
  auto rollout = make_rollout_policy(RolloutSettings{.samples = 16});
  std::uint64_t g = 0, r = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    g += play(*greedy, seed).first;
    r += play(*rollout, seed).first;
  }
  EXPECT_EQ(g, 324u);
  EXPECT_EQ(r, 277u);
}

}  // namespace
}  // namespace cosearch::mission

namespace cosearch::mission {
namespace {

TEST(SearchMission, InvalidConfigIsRefusedAtConstruction) {
  des::Kernel kernel;
  PerfectUploadLink link;
  ExternalSearchPolicy ext;
  MissionConfig cfg;
  cfg.uav.count = 2;
  cfg.uav.start_cells = {{0, 0}};  // one cell for two UAVs
  EXPECT_THROW(SearchMission(kernel, cfg, link, ext), InputError);
}

}  // namespace
}  // namespace cosearch::mission

namespace cosearch::mission {
namespace {

struct Variant {
  const char* name;
  MissionConfig cfg;
  bool must_finish;
};

std::vector<Variant> variants() {
  std::vector<Variant> v;
  MissionConfig small;  // 10 x 10 cells, one UAV, two targets
  small.area.width_m = small.area.height_m = 2000.0;
  small.uav.count = 1;
  small.tpm.targets = 2;
  v.push_back({"small", small, true});
  MissionConfig wide;  // r_c = 400 m: 13-cell footprint, reach 2
  wide.sensor.radius_m = 400.0;
  v.push_back({"wide_footprint", wide, true});
  MissionConfig five;
  five.uav.count = 5;
  v.push_back({"five_uavs", five, true});
  MissionConfig rect;  // 30 x 15 cells, targets on the border allowed
  rect.area.width_m = 6000.0;
  rect.area.height_m = 3000.0;
  rect.tpm.targets = 8;
  rect.tpm.targets_on_border = true;
  v.push_back({"rectangle", rect, true});
  MissionConfig unfrozen;  // false alarms can reopen cells: coverage may fall
  unfrozen.tpm.freeze_resolved = false;
  unfrozen.max_cycles = 200;
  v.push_back({"unfrozen", unfrozen, false});
  MissionConfig rough;  // prior centres off by N(0, 1 cell)
  rough.tpm.prior_error_sigma = 1.0;
  v.push_back({"prior_error", rough, true});
  return v;
}

TEST(SearchMission, ClassicalPoliciesCopeWithOtherScenarios) {
  for (const Variant& var : variants()) {
    for (std::string_view name : search_policy_names()) {
      des::Kernel kernel;
      PerfectUploadLink link;
      // The rollout with few samples: the checks are the same, its simulations are the cost.
      auto policy = name == "rollout" ? make_rollout_policy(RolloutSettings{.samples = 2})
                                      : make_search_policy(name);
      SearchMission m(kernel, var.cfg, link, *policy);
      for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        m.start_episode(des::SeedTree{seed});
        const EpisodeSummary s = m.run_episode();
        if (var.must_finish) {
          EXPECT_TRUE(s.cycles_to_completion.has_value()) << var.name << " " << name;
        }
        // The incremental statistics agree with a recount of the final map.
        EXPECT_EQ(m.last_result().resolved_cells, resolved_cells(m.gtpm(), m.model()))
            << var.name << " " << name;
        EXPECT_NEAR(m.last_result().total_uncertainty, total_uncertainty(m.gtpm(), m.model()),
                    1e-9);
        EXPECT_EQ(s.false_alarms, tally_targets(m.gtpm(), m.layout(), m.model()).false_alarms);
        EXPECT_EQ(m.view().unresolved.size(),
                  static_cast<std::size_t>(m.grid().cells() - m.last_result().resolved_cells));
      }
    }
  }
}

}  // namespace
}  // namespace cosearch::mission

namespace cosearch::mission {
namespace {
using namespace des::literals;

// An upload window that ends exactly at the fuse offset (0.5 s + 15 slots of 100 ms = 2 s)
// and only then decides that UAV 0 failed.
class LastSlotAtFuseLink final : public UploadLink {
 public:
  explicit LastSlotAtFuseLink(des::Kernel& k) : kernel_{k} {
    ev_ = kernel_.register_handler<SlotEnd>(*this, "test.slot_end");
  }
  void begin_upload(std::uint64_t, std::span<const UavState> uavs, des::Time start) override {
    mu_.assign(uavs.size(), 1);
    kernel_.schedule_at(start + 1500_ms, ev_, SlotEnd{});
  }
  std::span<const std::uint8_t> mu() const override { return mu_; }
  struct SlotEnd {
    int unused = 0;
  };
  void operator()(const SlotEnd&) { mu_[0] = 0; }

 private:
  des::Kernel& kernel_;
  des::EventType<SlotEnd> ev_;
  std::vector<std::uint8_t> mu_;
};

TEST(SearchMission, FuseRunsAfterARadioSlotEndingAtTheSameInstant) {
  des::Kernel kernel;
  LastSlotAtFuseLink link(kernel);
  ExternalSearchPolicy ext;
  SearchMission m(kernel, MissionConfig{}, link, ext);
  EXPECT_TRUE(validate(m.config(), /*upload_window_s=*/1.5).empty());
  m.start_episode(des::SeedTree{1});
  m.run_cycle();
  EXPECT_EQ(m.last_result().mu[0], 0);
  EXPECT_EQ(m.last_result().mu[1], 1);
}

// The oracle tour's first move: every UAV flies toward the first true target of its route in
// the exact team tour over the true targets (TeamTourPlanner on the layout, each needing its
// looks from the initial map), one Chebyshev cell closer, as all start beyond the footprint's
// reach of every target. The prior's centres are displaced from the targets
// (tpm.prior_error_sigma = 1 cell), so the map's blob centres are not the targets and tour,
// which plans over those centres, moves differently in the same view.
TEST(OracleTour, FirstMoveHeadsForItsPlannedTrueTarget) {
  des::Kernel kernel;
  PerfectUploadLink link;
  auto policy = make_search_policy("oracle-tour");
  MissionConfig cfg;
  cfg.tpm.prior_error_sigma = 1.0;
  SearchMission m(kernel, cfg, link, *policy);
  m.start_episode(des::SeedTree{5}.child("episode", 5));
  m.run_cycle();  // cycle 0 sensed and fused; the next decision is the one tested
  const SearchView v = m.view();
  ASSERT_EQ(v.truth.size(), 15u);
  std::vector<Cell> nodes;  // the true targets the map has not resolved (a displaced prior
  std::vector<int> need;    // clears some at once)
  for (const Cell t : v.truth) {
    const double q = v.gtpm.q[static_cast<std::size_t>(v.grid.index(t))];
    if (is_resolved(q, v.model)) continue;
    nodes.push_back(t);
    need.push_back(std::max(1, looks_needed(q, true, v.model)));
  }
  ASSERT_GE(nodes.size(), 3u);
  std::vector<Cell> starts;
  for (const UavState& u : v.uavs) starts.push_back(u.cell);
  TeamTourPlanner planner;
  const TeamTour tour = planner.plan(nodes, need, starts, v.footprint.reach);
  std::vector<Action> out(v.uavs.size());
  policy->choose(v, out);
  auto chebyshev = [](Cell a, Cell b) {
    return std::max(std::abs(a.x - b.x), std::abs(a.y - b.y));
  };
  int routed = 0;
  for (std::size_t i = 0; i < v.uavs.size(); ++i) {
    if (tour.routes[i].empty()) continue;
    ++routed;
    const Cell goal = nodes[static_cast<std::size_t>(tour.routes[i].front())];
    const Cell at = v.uavs[i].cell;
    ASSERT_GT(chebyshev(at, goal), v.footprint.reach + 1) << "UAV " << i;
    ASSERT_TRUE(v.masks[i].allows(out[i]));
    EXPECT_EQ(chebyshev(apply_action(v.uavs[i], out[i]).cell, goal), chebyshev(at, goal) - 1)
        << "UAV " << i;
  }
  EXPECT_EQ(routed, 3);
  std::vector<Action> tour_out(v.uavs.size());
  make_search_policy("tour")->choose(v, tour_out);
  EXPECT_NE(tour_out, out);
}

}  // namespace
}  // namespace cosearch::mission
