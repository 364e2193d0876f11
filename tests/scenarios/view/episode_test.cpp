// The view's data: episodes read back through the views, their frames, and the live feed
// giving the same frames as the replay of the stored run.
#include "scenarios/view/episode.h"

#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "analysis/run_writer.h"
#include "analysis/store.h"
#include "des/error.h"
#include "scenarios/config/scenario.h"
#include "scenarios/view/live_feed.h"
#include "scenarios/world/world.h"

namespace cosearch::scenarios::view {
namespace {

std::string temp_db(const char* name) {
  const auto p = std::filesystem::temp_directory_path() /
                 (std::string("cosearch_view_") + name + "_" + std::to_string(::getpid()) + ".db");
  std::filesystem::remove(p);
  std::filesystem::remove(p.string() + "-wal");
  std::filesystem::remove(p.string() + "-shm");
  return p.string();
}

// A hand-made run: a 2 x 2 grid, one UAV, two cycles, trace full with 2 slots per cycle.
std::int64_t write_tiny_run(analysis::Store& store) {
  analysis::RunInfo info;
  info.trace_level = analysis::TraceLevel::kFull;
  info.grid_x = 2;
  info.grid_y = 2;
  info.uavs = 1;
  info.channels = 4;
  info.slots_per_cycle = 2;
  info.spectrum_policy = "fixed";
  analysis::RunWriter w(info);
  const double p0[4] = {0.1, 0.2, 0.3, 0.5};  // p[y * nx + x]
  w.add_tpm(0, analysis::TpmStage::kInitial, 2, 2, p0);
  w.add_cycle({.episode = 0, .cycle = 1, .time_s = 10, .coverage = 0.25});
  w.add_cycle({.episode = 0, .cycle = 2, .time_s = 20, .coverage = 0.75});
  w.add_uav_cycle({.episode = 0, .cycle = 1, .uav = 0, .x = 0, .y = 0, .heading = 0, .mu = true,
                   .data_bits = 2e6});
  w.add_uav_cycle({.episode = 0, .cycle = 2, .uav = 0, .x = 1, .y = 0, .heading = 2, .mu = false,
                   .data_bits = 5e5});
  w.add_tpm_change({.episode = 0, .cycle = 1, .x = 0, .y = 0, .p = 0.01});
  w.add_tpm_change({.episode = 0, .cycle = 2, .x = 1, .y = 0, .p = 0.01});
  w.add_tpm_change({.episode = 0, .cycle = 2, .x = 1, .y = 1, .p = 0.99});
  for (int c = 1; c <= 2; ++c) {
    for (int s = 0; s < 2; ++s) {
      w.add_slot({.episode = 0, .cycle = c, .slot = s, .uav = 0, .channel = s + 1,
                  .jammed = c == 2 && s == 1});
      w.add_jammer_slot({.episode = 0, .cycle = c, .slot = s, .jammer = 0, .channel = 2});
    }
  }
  w.add_target({.episode = 0, .target = 0, .x = 1, .y = 1, .found = true});
  analysis::EpisodeRow ep;
  ep.cycles = 2;
  ep.initial_coverage = 0;
  ep.final_coverage = 0.75;
  w.add_episode(ep);
  return w.commit(store);
}

TEST(ViewEpisode, ReadsAStoredEpisodeThroughTheViews) {
  const std::string path = temp_db("tiny");
  std::int64_t run = 0;
  {
    analysis::Store store(path);
    run = write_tiny_run(store);
  }
  analysis::Store store(path, {.read_only = true});
  const EpisodeData ep = load_episode(store, run, 0);
  ASSERT_EQ(ep.cycles.size(), 2U);
  EXPECT_EQ(ep.meta.nx, 2);
  EXPECT_EQ(ep.meta.trace_level, "full");
  ASSERT_EQ(ep.initial_p.size(), 4U);
  EXPECT_DOUBLE_EQ(ep.initial_p[3], 0.5);  // cell (1, 1)
  EXPECT_DOUBLE_EQ(ep.cycles[1].coverage, 0.75);
  EXPECT_EQ(ep.cycles[1].uavs[0].x, 1);
  EXPECT_FALSE(ep.cycles[1].uavs[0].mu);
  EXPECT_EQ(ep.cycles[0].uploads_ok, 1);
  ASSERT_EQ(ep.cycles[1].changes.size(), 2U);
  EXPECT_TRUE(ep.has_map_changes);
  ASSERT_TRUE(ep.cycles[1].has_slots);
  EXPECT_EQ(ep.cycles[1].channel[1], 2);  // slot 1, UAV 0
  EXPECT_EQ(ep.cycles[1].flags[1], 1);    // jammed
  EXPECT_EQ(ep.cycles[1].jammed[0], std::uint64_t{1} << 2);
  ASSERT_EQ(ep.targets.size(), 1U);
  EXPECT_EQ(ep.targets[0].found, 1);

  // Cycle 2's frame: the UAV at (1, 0) with mu = 0 and heading 2, 0.5 Mbit, the two changed
  // cells as codes (0.01 <= eta_0 = 0.05: resolved absent, 0; 0.99 >= eta_1: present, 1000),
  // slots as channel * 4 + flags (1*4+0,
  // 2*4+1) and channel 2 jammed in both slots.
  EXPECT_EQ(frame_json(ep, ep.cycles[1]),
            "{\"c\":2,\"cov\":0.75,\"ok\":0,\"mbit\":0.5,\"u\":[[1,0,0,2]],"
            "\"d\":[1,0,0,1,1,1000],\"s\":[4,9],\"j\":[[2],[2]]}");
  EXPECT_NE(frames_json(ep, 1, 64).find("\"c\":2"), std::string::npos);
  EXPECT_EQ(frames_json(ep, 3, 64).find("\"c\":"), std::string::npos);  // past the end: none
  EXPECT_THROW(load_episode(store, run, 1), InputError);
  EXPECT_THROW(load_episode(store, run + 1, 0), InputError);
  std::filesystem::remove(path);
}

// The codes follow the mission's resolved tests: eta_0 = 0.05 is Q = ln(19) = 2.944, and a
// filler cell sits exactly there (within the 1e-9 tolerance), so it is resolved (code 0).
TEST(ViewEpisode, CellCodesFollowTheResolvedTests) {
  const mission::TpmModel m = mission::make_tpm_model({}, {});
  EXPECT_EQ(cell_code(0.05, m), 0);
  EXPECT_EQ(cell_code(0.0500001, m), 50);  // just above eta_0: unresolved, 0.050 -> 50
  EXPECT_EQ(cell_code(0.5, m), 500);
  EXPECT_EQ(cell_code(0.95, m), 1000);
  EXPECT_EQ(cell_code(0.9994, m), 1000);
  EXPECT_EQ(cell_code(0.9499, m), 950);
}

TEST(ViewEpisode, HeaderSaysWhatACyclesTraceLacks) {
  const std::string path = temp_db("lacks");
  Scenario sc = Scenario::defaults({{"run.trace", "cycles"}, {"run.episodes", "1"}});
  {
    World world(sc, "fixed", "lawnmower");
    analysis::Store store(path);
    analysis::RunWriter writer(make_run_info(sc, "run", "fixed", "lawnmower"));
    EpisodeStats st;
    world.run_episode(0, &writer, st);
    writer.commit(store);
  }
  analysis::Store store(path, {.read_only = true});
  const EpisodeData ep = load_episode(store, 1, 0);
  const std::string h = header_json(ep, false);
  EXPECT_NE(h.find("no channel waterfall"), std::string::npos) << h;
  EXPECT_NE(h.find("\"reach\":1"), std::string::npos);  // 300 m over 200 m cells: 3 x 3
  EXPECT_NE(h.find("\"gcs\":[12.5,12.5]"), std::string::npos) << h;  // the area centre
  EXPECT_FALSE(ep.cycles.front().has_slots);
  std::filesystem::remove(path);
}

// The map after the last cycle, rebuilt from the initial map and every cycle's changes,
// equals the stored final map; and a live feed on the writer gives byte for byte the frames
// that the replay of the committed run gives.
TEST(ViewEpisode, LiveFramesEqualTheReplayAndChangesRebuildTheFinalMap) {
  const std::string path = temp_db("live");
  Scenario sc = Scenario::defaults({{"run.trace", "full"}, {"run.episodes", "2"}});
  const analysis::RunInfo info = make_run_info(sc, "run", "sweep-predict", "greedy");
  RunMeta meta;
  meta.trace_level = "full";
  meta.nx = *info.grid_x;
  meta.ny = *info.grid_y;
  meta.uavs = *info.uavs;
  meta.channels = *info.channels;
  meta.slots_per_cycle = *info.slots_per_cycle;
  LiveFeed feed(meta);
  std::int64_t run = 0;
  {
    World world(sc, "sweep-predict", "greedy");
    analysis::Store store(path);
    analysis::RunWriter writer(info);
    writer.set_observer(&feed);
    for (int e = 0; e < 2; ++e) {
      EpisodeStats st;
      ASSERT_TRUE(world.run_episode(e, &writer, st));
    }
    run = writer.commit(store);
    feed.finish(run);
  }
  analysis::Store store(path, {.read_only = true});
  auto lock = feed.lock();
  ASSERT_EQ(feed.episodes().size(), 2U);
  for (std::int64_t e = 0; e < 2; ++e) {
    const EpisodeData replay = load_episode(store, run, e);
    const EpisodeData& live = *feed.episodes()[static_cast<std::size_t>(e)];
    ASSERT_EQ(live.cycles.size(), replay.cycles.size());
    ASSERT_GT(replay.cycles.size(), 10U);
    for (std::size_t k = 0; k < replay.cycles.size(); ++k) {
      ASSERT_EQ(frame_json(live, live.cycles[k]), frame_json(replay, replay.cycles[k])) << k;
    }
    EXPECT_EQ(live.initial_p, replay.initial_p);
    std::vector<double> p = replay.initial_p;
    for (const CycleFrame& f : replay.cycles) {
      for (const MapChange& c : f.changes) p[static_cast<std::size_t>(c.y * meta.nx + c.x)] = c.p;
    }
    const auto final_map = store.query(fmt::format(
        "SELECT x, y, p FROM tpm_map WHERE run_id = {} AND episode = {} AND stage = 'final'", run, e));
    ASSERT_EQ(final_map.rows.size(), p.size());
    for (const auto& r : final_map.rows) {
      const auto x = std::get<std::int64_t>(r[0]), y = std::get<std::int64_t>(r[1]);
      EXPECT_EQ(p[static_cast<std::size_t>(y * meta.nx + x)], std::get<double>(r[2])) << x << "," << y;
    }
    // A frame is a few KB at most: 3 UAVs, a few footprints of changed cells, 10 slots.
    for (const CycleFrame& f : replay.cycles) EXPECT_LT(frame_json(replay, f).size(), 4096U);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace cosearch::scenarios::view
