#include "scenarios/world/world.h"

#include <gtest/gtest.h>

#include "analysis/store.h"
#include "mission/bounds.h"
#include "mission/policy.h"
#include "mission/upload_link.h"

namespace cosearch::scenarios {
namespace {

Scenario small(std::uint64_t seed, const std::string& trace = "full") {
  return Scenario::defaults({{"run.seed", std::to_string(seed)}, {"run.trace", trace}});
}

/// Every row of every table of the run, times excluded, as text.
std::string dump(analysis::Store& store, std::int64_t run) {
  std::string out;
  for (const char* table : {"episodes", "cycles", "uav_cycles", "slots", "jammer_slots", "events",
                            "targets", "tpm"}) {
    const auto t = store.query(fmt::format(
        "SELECT * FROM {} WHERE run_id = {} ORDER BY 1,2,3,4,5", table, run));
    for (const auto& row : t.rows) {
      for (std::size_t c = 0; c < row.size(); ++c) {
        if (t.columns[c] == "run_id" || t.columns[c] == "wall_s") continue;
        std::visit([&](const auto& v) {
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::monostate>) out += "NULL";
          else out += fmt::format("{}", v);
        }, row[c]);
        out += '|';
      }
      out += '\n';
    }
  }
  return out;
}

std::int64_t run_into(analysis::Store& store, const Scenario& sc, int episodes) {
  World w(sc, "sweep-predict", "greedy");
  analysis::RunWriter writer(make_run_info(sc, "test", "sweep-predict", "greedy"));
  for (int e = 0; e < episodes; ++e) {
    EpisodeStats st;
    EXPECT_TRUE(w.run_episode(e, &writer, st));
  }
  return writer.commit(store);
}

TEST(World, SameSeedGivesTheSameTraceBitForBit) {
  analysis::Store store(::testing::TempDir() + "/world_same.db");
  const std::int64_t a = run_into(store, small(7), 2);
  const std::int64_t b = run_into(store, small(7), 2);
  const std::string da = dump(store, a), db = dump(store, b);
  EXPECT_GT(da.size(), 10000u);  // slots, events and maps are all there
  EXPECT_EQ(da, db);
}

TEST(World, AnotherSeedGivesAnotherTrace) {
  analysis::Store store(::testing::TempDir() + "/world_other.db");
  const std::int64_t a = run_into(store, small(7, "cycles"), 1);
  const std::int64_t b = run_into(store, small(8, "cycles"), 1);
  EXPECT_NE(dump(store, a), dump(store, b));
}

TEST(World, EpisodeKDoesNotDependOnTheEpisodesBeforeIt) {
  // Layouts and sensor streams come from (seed, episode); the search part of episode 1 is the
  // same whether or not episode 0 ran first, with perfect spectrum collaboration.
  const Scenario sc = small(3, "summary");
  World a(sc, "perfect", "greedy"), b(sc, "perfect", "greedy");
  EpisodeStats s0, s1, t1;
  a.run_episode(0, nullptr, s0);
  a.run_episode(1, nullptr, s1);
  b.run_episode(1, nullptr, t1);
  EXPECT_EQ(s1.search.cycles, t1.search.cycles);
  EXPECT_EQ(s1.search.targets_found, t1.search.targets_found);
}

TEST(World, PerfectSpectrumRunsNoSlotsAndAllUploadsSucceed) {
  World w(small(5, "summary"), "perfect", "greedy");
  EpisodeStats st;
  w.run_episode(0, nullptr, st);
  EXPECT_EQ(st.slots, 0u);
  EXPECT_DOUBLE_EQ(st.upload_success(), 1.0);
  EXPECT_TRUE(st.search.cycles_to_completion.has_value());
  EXPECT_DOUBLE_EQ(st.search.final_coverage, 1.0);
}

TEST(World, UploadWindowRunsNcSlotsPerCycle) {
  World w(small(5, "summary"), "genie", "greedy");
  EpisodeStats st;
  w.run_episode(0, nullptr, st);
  // N_c = 10 slots in every search cycle; the genie never loses an upload (MODEL §4: at least
  // 13 channels are free in every slot), and reaches the interference-free sum rate.
  EXPECT_EQ(st.slots, 10 * st.search.cycles);
  EXPECT_DOUBLE_EQ(st.upload_success(), 1.0);
  EXPECT_NEAR(st.genie_fraction(), 1.0, 1e-9);
  EXPECT_EQ(st.jammed, 0u);
  EXPECT_EQ(st.collided, 0u);
}

TEST(World, BoundsAreTheMissionsOwnAndLeaveTheEpisodeAlone) {
  // set_bounds computes completion_bounds on the episode's initial map, layout and start
  // cells (the same call on a mission started with the same seeds), and changes nothing the
  // episode does: the same cycles and the same trace as without it.
  const Scenario sc = small(4, "cycles");
  World plain(sc, "perfect", "greedy"), bounded(sc, "perfect", "greedy");
  bounded.set_bounds(true);
  EpisodeStats a, b;
  plain.run_episode(2, nullptr, a);
  bounded.run_episode(2, nullptr, b);
  EXPECT_FALSE(a.bounds.has_value());
  ASSERT_TRUE(b.bounds.has_value());
  EXPECT_EQ(a.search.cycles, b.search.cycles);
  EXPECT_EQ(plain.fingerprint(), bounded.fingerprint());

  des::Kernel kernel;
  mission::PerfectUploadLink link;
  auto policy = mission::make_search_policy("greedy");
  mission::SearchMission m(kernel, mission::MissionConfig{}, link, *policy);
  m.start_episode(plain.episode_seeds(2));
  const mission::CompletionBounds ref = mission::completion_bounds(
      m.initial_map(), m.layout(), m.start_cells(), m.footprint(), m.model());
  ASSERT_TRUE(ref.tour.has_value());
  EXPECT_EQ(b.bounds->tour, ref.tour);
  EXPECT_EQ(b.bounds->confirmation, 15);  // 15 targets x 3 looks / (3 UAVs x 1 per footprint)
  EXPECT_EQ(b.bounds->best(), ref.best());
  // No episode without a wrong clearing finishes before the bound (ideal readings are the best
  // case).
  if (b.search.targets_wrongly_cleared == 0) {
    EXPECT_GE(b.search.cycles, static_cast<std::uint64_t>(ref.best()));
  }

  analysis::Store store(::testing::TempDir() + "/world_bounds.db");
  analysis::RunWriter writer(make_run_info(sc, "test", "perfect", "greedy"));
  EpisodeStats c;
  bounded.run_episode(2, &writer, c);
  const std::int64_t run = writer.commit(store);
  const auto t = store.query(
      fmt::format("SELECT tour, best FROM episode_bounds WHERE run_id = {} AND episode = 2", run));
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(std::get<std::int64_t>(t.rows[0][0]), *ref.tour);
  EXPECT_EQ(std::get<std::int64_t>(t.rows[0][1]), ref.best());
}

TEST(World, UnknownPolicyNamesAreInputErrors) {
  EXPECT_THROW(World(small(1), "nope", "greedy"), InputError);
  EXPECT_THROW(World(small(1), "genie", "nope"), InputError);
}

}  // namespace
}  // namespace cosearch::scenarios
