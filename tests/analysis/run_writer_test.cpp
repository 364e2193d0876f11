#include "analysis/run_writer.h"

#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "analysis/event_recorder.h"
#include "analysis/query.h"
#include "des/kernel.h"
#include "tests/analysis/temp_dir.h"

namespace cosearch::analysis {
namespace {

using testing::TempDir;

double real(const Value& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}
std::int64_t integer(const Value& v) { return std::get<std::int64_t>(v); }
bool is_null(const Value& v) { return std::holds_alternative<std::monostate>(v); }

// Column `name` of row `row` of `t`.
const Value& at(const ResultTable& t, std::size_t row, const std::string& name) {
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    if (t.columns[c] == name) return t.rows.at(row).at(c);
  }
  ADD_FAILURE() << "no column " << name;
  static const Value null_value;
  return null_value;
}

RunInfo paper_info(TraceLevel level = TraceLevel::kCycles) {
  return RunInfo{.scenario_path = "scenarios/paper.ini",
                 .scenario_text = "[run]\nseed = 7\n",
                 .seed = 7,
                 .git_revision = "abc123",
                 .spectrum_policy = "sweep-predict",
                 .search_policy = "greedy",
                 .episodes = 2,
                 .trace_level = level,
                 .uavs = 3,
                 .channels = 16,
                 .jammers = 3,
                 .slots_per_cycle = 10};
}

// Two episodes with round numbers (3 UAVs, N_c = 10):
// episode 0: 20 cycles, completed, 200 slots, 6 of 8 Mbit/s genie, 75% uploads, 50 switches,
//            30 jammed and 12 collided UAV-slots of 600;
// episode 1: 30 cycles, cut, 300 slots, 3 of 6 Mbit/s, 50% uploads, 30 switches.
void add_two_episodes(RunWriter& w) {
  w.add_episode({.episode = 0,
                 .seed = 11,
                 .cycles = 20,
                 .completed = true,
                 .initial_coverage = 0.784,
                 .final_coverage = 1.0,
                 .targets = 15,
                 .targets_found = 13,
                 .wrongly_cleared = 2,
                 .slots = 200,
                 .mean_sum_rate_bps = 6e6,
                 .genie_sum_rate_bps = 8e6,
                 .upload_success_rate = 0.75,
                 .switches = 50,
                 .jammed_uav_slots = 30,
                 .collided_uav_slots = 12,
                 .total_reward = 100});
  w.add_episode({.episode = 1,
                 .seed = 12,
                 .cycles = 30,
                 .completed = false,
                 .initial_coverage = 0.784,
                 .final_coverage = 0.9,
                 .targets = 15,
                 .targets_found = 10,
                 .wrongly_cleared = 1,
                 .slots = 300,
                 .mean_sum_rate_bps = 3e6,
                 .genie_sum_rate_bps = 6e6,
                 .upload_success_rate = 0.5,
                 .switches = 30,
                 .jammed_uav_slots = 0,
                 .collided_uav_slots = 0,
                 .total_reward = 80});
  for (int k = 1; k <= 3; ++k) {
    w.add_cycle({.episode = 0,
                 .cycle = k,
                 .time_s = 10.0 * k,
                 .coverage = 0.8 + 0.1 * (k - 1),
                 .uncertainty = 100.0 - k,
                 .uploads_ok = 3,
                 .reward = 1});
  }
}

TEST(RunWriter, ThroughputViewGivesMbitPerSecondAndGenieFraction) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info());
  add_two_episodes(w);
  const std::int64_t id = w.commit(store);
  const ResultTable t = store.query("SELECT * FROM throughput ORDER BY episode");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(integer(at(t, 0, "run_id")), id);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "mean_sum_rate_mbps")), 6.0);  // 6e6 bit/s
  EXPECT_DOUBLE_EQ(real(at(t, 0, "genie_fraction")), 0.75);     // 6 / 8
  EXPECT_DOUBLE_EQ(real(at(t, 0, "upload_success_rate")), 0.75);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "switches_per_slot")), 0.25);  // 50 / 200
  EXPECT_DOUBLE_EQ(real(at(t, 0, "jammed_fraction")), 0.05);    // 30 / (200 x 3)
  EXPECT_DOUBLE_EQ(real(at(t, 0, "collided_fraction")), 0.02);  // 12 / 600
  EXPECT_DOUBLE_EQ(real(at(t, 1, "mean_sum_rate_mbps")), 3.0);
  EXPECT_DOUBLE_EQ(real(at(t, 1, "genie_fraction")), 0.5);     // 3 / 6
  EXPECT_DOUBLE_EQ(real(at(t, 1, "switches_per_slot")), 0.1);  // 30 / 300
}

TEST(RunWriter, SearchStepsIsNullForEpisodesThatDidNotComplete) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info());
  add_two_episodes(w);
  w.commit(store);
  const ResultTable t = store.query("SELECT * FROM search_steps ORDER BY episode");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(integer(at(t, 0, "cycles_to_completion")), 20);
  EXPECT_TRUE(is_null(at(t, 1, "cycles_to_completion")));
  EXPECT_EQ(integer(at(t, 1, "cycles")), 30);
  EXPECT_EQ(integer(at(t, 0, "wrongly_cleared")), 2);
}

TEST(RunWriter, CoverageCurveStartsAtTheInitialCoverage) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info());
  add_two_episodes(w);
  w.commit(store);
  const ResultTable t = store.query("SELECT cycle, coverage FROM coverage_curve");
  // Episode 0 has cycle rows 1..3 plus cycle 0 from initial_coverage; episode 1 has none.
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(integer(t.rows[0][0]), 0);
  EXPECT_DOUBLE_EQ(real(t.rows[0][1]), 0.784);
  EXPECT_EQ(integer(t.rows[3][0]), 3);
  EXPECT_DOUBLE_EQ(real(t.rows[3][1]), 1.0);  // 0.8 + 0.1 x 2
}

TEST(RunWriter, RunSummaryWeightsBySlotsAndCycles) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info());
  add_two_episodes(w);
  const std::int64_t id = w.commit(store);
  const ResultTable t = read_view(store, "run_summary", id);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(std::get<std::string>(at(t, 0, "status")), "done");
  EXPECT_EQ(integer(at(t, 0, "episodes")), 2);
  // (6e6 x 200 + 3e6 x 300) / 500 = 4.2e6 bit/s
  EXPECT_DOUBLE_EQ(real(at(t, 0, "mean_sum_rate_mbps")), 4.2);
  // 2.1e9 / (8e6 x 200 + 6e6 x 300) = 2.1 / 3.4
  EXPECT_DOUBLE_EQ(real(at(t, 0, "genie_fraction")), 21.0 / 34.0);
  // (0.75 x 20 + 0.5 x 30) / 50
  EXPECT_DOUBLE_EQ(real(at(t, 0, "upload_success_rate")), 0.6);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "completion_rate")), 0.5);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "mean_cycles_to_completion")), 20.0);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "mean_cycles")), 25.0);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "mean_final_coverage")), 0.95);
}

TEST(RunWriter, RunsRowHoldsWhatWasRun) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunInfo info = paper_info();
  info.seed = 0xFFFFFFFFFFFFFFFFULL;  // stored as its signed bit pattern
  RunWriter w(info);
  const std::int64_t id = w.commit(store);
  const ResultTable t = store.query(fmt::format("SELECT * FROM runs WHERE run_id = {}", id));
  EXPECT_EQ(std::get<std::string>(at(t, 0, "scenario_text")), "[run]\nseed = 7\n");
  EXPECT_EQ(integer(at(t, 0, "seed")), -1);
  EXPECT_EQ(std::get<std::string>(at(t, 0, "trace_level")), "cycles");
  EXPECT_EQ(std::get<std::string>(at(t, 0, "kind")), "run");
  EXPECT_TRUE(is_null(at(t, 0, "error")));
  EXPECT_TRUE(is_null(at(t, 0, "label")));
  EXPECT_EQ(std::get<std::string>(at(t, 0, "started_at")).size(), 24u);
  EXPECT_EQ(std::get<std::string>(at(t, 0, "finished_at")).size(), 24u);
  EXPECT_GE(real(at(t, 0, "wall_s")), 0.0);
}

TEST(RunWriter, FailedRunLeavesOnlyItsRunsRow) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info(TraceLevel::kFull));
  add_two_episodes(w);
  w.add_slot({.episode = 0, .cycle = 1, .slot = 0, .uav = 0, .channel = 3});
  w.add_param("jammer.count", "3");
  const std::int64_t id = w.abandon(store, RunStatus::kFailed, "radio: SINR is NaN");
  const ResultTable t = store.query("SELECT run_id, status, error FROM runs");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(integer(t.rows[0][0]), id);
  EXPECT_EQ(std::get<std::string>(t.rows[0][1]), "failed");
  EXPECT_EQ(std::get<std::string>(t.rows[0][2]), "radio: SINR is NaN");
  for (const char* table : {"episodes", "cycles", "slots", "run_params"}) {
    EXPECT_EQ(integer(store.query(fmt::format("SELECT count(*) FROM {}", table)).rows[0][0]), 0)
        << table;
  }
  EXPECT_EQ(w.row_count(), 0u);
}

TEST(RunWriter, InterruptedRunIsMarkedInterrupted) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info());
  w.abandon(store, RunStatus::kInterrupted, "interrupted (SIGINT)");
  EXPECT_EQ(std::get<std::string>(store.query("SELECT status FROM runs").rows[0][0]),
            "interrupted");
}

TEST(RunWriter, CommitThatFailsRollsBackEverything) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info());
  add_two_episodes(w);
  w.add_episode({.episode = 0});  // duplicate key: the whole run must vanish
  EXPECT_THROW(w.commit(store), StoreError);
  EXPECT_EQ(integer(store.query("SELECT count(*) FROM runs").rows[0][0]), 0);
  EXPECT_EQ(integer(store.query("SELECT count(*) FROM episodes").rows[0][0]), 0);
  // The store is still usable, and the writer can record the failure.
  w.abandon(store, RunStatus::kFailed, "duplicate episode");
  EXPECT_EQ(integer(store.query("SELECT count(*) FROM runs").rows[0][0]), 1);
}

TEST(RunWriter, TraceLevelDecidesWhichRowsAreKept) {
  TempDir dir;
  Store store(dir.file("a.db"));
  auto fill = [](RunWriter& w) {
    add_two_episodes(w);
    w.add_uav_cycle({.episode = 0, .cycle = 1, .uav = 0, .x = 0, .y = 0, .heading = 2, .mu = true});
    w.add_target({.episode = 0, .target = 0, .x = 5, .y = 6, .found = true});
    const double p[] = {0.05, 0.5, 0.05, 0.95};
    w.add_tpm(0, TpmStage::kInitial, 2, 2, p);
    w.add_slot({.episode = 0, .cycle = 1, .slot = 0, .uav = 0, .channel = 3, .rate_bps = 1e6});
    w.add_jammer_slot({.episode = 0, .cycle = 1, .slot = 0, .jammer = 0, .channel = 4});
  };
  std::int64_t ids[3];
  for (TraceLevel level : {TraceLevel::kSummary, TraceLevel::kCycles, TraceLevel::kFull}) {
    RunWriter w(paper_info(level));
    fill(w);
    ids[static_cast<int>(level)] = w.commit(store);
  }
  auto count = [&](const char* table, std::int64_t id) {
    return integer(store.query(fmt::format("SELECT count(*) FROM {} WHERE run_id = {}", table, id))
                       .rows[0][0]);
  };
  // summary: episodes only
  EXPECT_EQ(count("episodes", ids[0]), 2);
  EXPECT_EQ(count("cycles", ids[0]) + count("uav_cycles", ids[0]) + count("tpm", ids[0]), 0);
  EXPECT_EQ(count("slots", ids[0]), 0);
  // cycles: + cycles, uav_cycles, targets, tpm
  EXPECT_EQ(count("cycles", ids[1]), 3);
  EXPECT_EQ(count("uav_cycles", ids[1]), 1);
  EXPECT_EQ(count("targets", ids[1]), 1);
  EXPECT_EQ(count("tpm", ids[1]), 4);
  EXPECT_EQ(count("slots", ids[1]) + count("jammer_slots", ids[1]), 0);
  // full: + slots, jammer_slots
  EXPECT_EQ(count("slots", ids[2]), 1);
  EXPECT_EQ(count("jammer_slots", ids[2]), 1);
  // add_tpm's p[y * nx + x]: cell (1, 1) is p[3]
  EXPECT_DOUBLE_EQ(real(store
                            .query(fmt::format("SELECT p FROM tpm_map WHERE run_id = {} AND "
                                               "x = 1 AND y = 1",
                                               ids[1]))
                            .rows[0][0]),
                   0.95);
}

TEST(RunWriter, SlotChoicesNumberSlotsAcrossCycles) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info(TraceLevel::kFull));
  w.add_slot({.episode = 0,
              .cycle = 2,
              .slot = 3,
              .uav = 1,
              .channel = 5,
              .rate_bps = 2.5e6,
              .switched = true});
  w.add_jammer_slot({.episode = 0, .cycle = 2, .slot = 3, .jammer = 0, .channel = 5});
  w.add_jammer_slot(
      {.episode = 0, .cycle = 2, .slot = 3, .jammer = 1, .channel = 5, .overlap = 0.5});
  w.commit(store);
  const ResultTable s = store.query("SELECT slot_index, rate_mbps, switched FROM slot_choices");
  EXPECT_EQ(integer(s.rows.at(0)[0]), 13);  // (2 - 1) x 10 + 3
  EXPECT_DOUBLE_EQ(real(s.rows[0][1]), 2.5);
  EXPECT_EQ(integer(s.rows[0][2]), 1);
  const ResultTable j = store.query("SELECT channel, jammers, overlap FROM jammed_channels");
  ASSERT_EQ(j.rows.size(), 1u);
  EXPECT_EQ(integer(j.rows[0][1]), 2);
  EXPECT_DOUBLE_EQ(real(j.rows[0][2]), 1.0);
}

// 70 rows = two multi-row batches of 32 plus 6 single-row inserts: every field of every row
// must come back as written.
TEST(RunWriter, BatchedInsertsKeepEveryRowExactly) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info(TraceLevel::kFull));
  for (int i = 0; i < 70; ++i) {
    w.add_slot({.episode = i / 30, .cycle = 1 + i / 10, .slot = i % 10, .uav = 0,
                .channel = i % 16, .time_s = 0.1 * i, .sinr_db = -3.5 + i,
                .rate_bps = 1000.0 * i + 0.25, .jammed = i % 2 == 0, .collided = i % 3 == 0,
                .switched = i % 5 == 0});
    w.add_event({.episode = 0,
                 .seq = static_cast<std::uint64_t>(i),
                 .time_ns = std::int64_t{7} * i,
                 .type = i % 4,
                 .priority = i % 16});
  }
  w.commit(store);
  const ResultTable t = store.query(
      "SELECT episode, cycle, slot, channel, time_s, sinr_db, rate_bps, jammed, collided, "
      "switched FROM slots ORDER BY episode, cycle, slot");
  ASSERT_EQ(t.rows.size(), 70u);
  for (int i = 0; i < 70; ++i) {
    const auto& r = t.rows[static_cast<std::size_t>(i)];
    EXPECT_EQ(integer(r[0]), i / 30);
    EXPECT_EQ(integer(r[1]), 1 + i / 10);
    EXPECT_EQ(integer(r[2]), i % 10);
    EXPECT_EQ(integer(r[3]), i % 16);
    EXPECT_EQ(real(r[4]), 0.1 * i);
    EXPECT_EQ(real(r[5]), -3.5 + i);
    EXPECT_EQ(real(r[6]), 1000.0 * i + 0.25);
    EXPECT_EQ(integer(r[7]), i % 2 == 0 ? 1 : 0);
    EXPECT_EQ(integer(r[8]), i % 3 == 0 ? 1 : 0);
    EXPECT_EQ(integer(r[9]), i % 5 == 0 ? 1 : 0);
  }
  const ResultTable e =
      store.query("SELECT seq, time_ns, type, priority FROM events ORDER BY seq");
  ASSERT_EQ(e.rows.size(), 70u);
  EXPECT_EQ(integer(e.rows[69][1]), 7 * 69);
  EXPECT_EQ(integer(e.rows[69][3]), 69 % 16);
}

TEST(RunWriter, SweepSummaryGroupsRunsOfOneCell) {
  TempDir dir;
  Store store(dir.file("a.db"));
  for (int seed = 1; seed <= 2; ++seed) {
    RunInfo info = paper_info(TraceLevel::kSummary);
    info.batch = "sweep-1";
    info.label = "jammer.count=3";
    info.seed = static_cast<std::uint64_t>(seed);
    RunWriter w(info);
    w.add_param("jammer.count", "3");
    w.add_episode({.episode = 0,
                   .cycles = std::int64_t{10} * seed,
                   .completed = true,
                   .slots = 100,
                   .mean_sum_rate_bps = 2e6 * seed,
                   .genie_sum_rate_bps = 8e6});
    w.commit(store);
  }
  const ResultTable t = store.query("SELECT * FROM sweep_summary");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(integer(at(t, 0, "runs")), 2);
  EXPECT_EQ(integer(at(t, 0, "jammers")), 3);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "mean_sum_rate_mbps")), 3.0);  // (2 + 4) / 2, equal slots
  EXPECT_DOUBLE_EQ(real(at(t, 0, "genie_fraction")), 0.375);    // 3 / 8
  EXPECT_DOUBLE_EQ(real(at(t, 0, "mean_cycles_to_completion")), 15.0);
  const ResultTable p = store.query("SELECT DISTINCT key, value FROM run_parameters");
  ASSERT_EQ(p.rows.size(), 1u);
  EXPECT_EQ(std::get<std::string>(p.rows[0][1]), "3");
}

TEST(RunWriter, TrainingCurveKeepsNullableExtras) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunInfo info = paper_info(TraceLevel::kSummary);
  info.kind = "train";
  RunWriter w(info);
  w.add_train_episode({.task = "spectrum",
                       .algo = "mappo",
                       .episode = 0,
                       .reward = 1.5,
                       .steps = 1000,
                       .genie_fraction = 0.8});
  w.add_train_episode(
      {.task = "spectrum", .algo = "mappo", .episode = 1, .reward = 2.5, .steps = 1000});
  w.commit(store);
  const ResultTable t = store.query("SELECT * FROM training_curve ORDER BY episode");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(real(at(t, 1, "reward")), 2.5);
  EXPECT_DOUBLE_EQ(real(at(t, 0, "genie_fraction")), 0.8);
  EXPECT_TRUE(is_null(at(t, 1, "genie_fraction")));
  EXPECT_TRUE(is_null(at(t, 0, "wall_s")));
}

TEST(RunWriter, EpisodeBoundsAreKeptAtEveryTraceLevelWithANullTour) {
  // Bounds are per episode like the episodes rows, so even a summary run keeps them; a layout
  // of more than 16 targets has no tour bound (NULL), and the ratio query of SCHEMA.md reads
  // 20 + 30 cycles over tours of 16 and (none): 50 / 16 over the episodes that have one.
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info(TraceLevel::kSummary));
  add_two_episodes(w);
  w.add_episode_bounds(
      {.episode = 0, .look_count = 7, .confirmation = 15, .reach = 12, .tour = 16, .best = 16});
  w.add_episode_bounds(
      {.episode = 1, .look_count = 9, .confirmation = 17, .reach = 14, .tour = {}, .best = 17});
  const std::int64_t run = w.commit(store);
  const ResultTable t = store.query(
      fmt::format("SELECT * FROM episode_bounds WHERE run_id = {} ORDER BY episode", run));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(integer(at(t, 0, "tour")), 16);
  EXPECT_EQ(integer(at(t, 0, "confirmation")), 15);
  EXPECT_TRUE(is_null(at(t, 1, "tour")));
  EXPECT_EQ(integer(at(t, 1, "best")), 17);
  const ResultTable r = store.query(
      "SELECT sum(e.cycles) * 1.0 / sum(b.tour) AS ratio, sum(e.cycles) AS cycles FROM episodes e "
      "JOIN episode_bounds b USING (run_id, episode) WHERE b.tour IS NOT NULL");
  EXPECT_DOUBLE_EQ(real(at(r, 0, "ratio")), 20.0 / 16.0);
}

struct Ping {
  int left;
};
struct PingHandler {
  des::Kernel* kernel;
  des::EventType<Ping> type;
  void operator()(const Ping& p) {
    if (p.left > 0) kernel->schedule_in(des::Time::from_ms(100), type, Ping{p.left - 1});
  }
};

TEST(EventRecorder, RecordsEveryEventWithItsTypeNameAtTraceFull) {
  TempDir dir;
  Store store(dir.file("a.db"));
  RunWriter w(paper_info(TraceLevel::kFull));
  des::Kernel kernel;
  PingHandler h{&kernel, {}};
  h.type = kernel.register_handler<Ping>(h, "radio.ping");
  kernel.schedule_at(des::Time::from_ms(0), h.type, Ping{3});
  {
    EventRecorder recorder(w, kernel, /*episode=*/4);
    kernel.run();
    EXPECT_EQ(recorder.recorded(), 4u);  // Ping{3}, {2}, {1}, {0}
  }
  w.commit(store);
  const ResultTable t = store.query("SELECT episode, time_ns, name FROM event_trace ORDER BY seq");
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(integer(t.rows[0][0]), 4);
  EXPECT_EQ(integer(t.rows[3][1]), 300'000'000);  // three hops of 100 ms
  EXPECT_EQ(std::get<std::string>(t.rows[3][2]), "radio.ping");
}

TEST(EventRecorder, DoesNothingBelowTraceFull) {
  RunWriter w(paper_info(TraceLevel::kCycles));
  des::Kernel kernel;
  PingHandler h{&kernel, {}};
  h.type = kernel.register_handler<Ping>(h, "ping");
  kernel.schedule_at(des::Time::from_ms(0), h.type, Ping{2});
  EventRecorder recorder(w, kernel, 0);
  kernel.run();
  EXPECT_EQ(recorder.recorded(), 0u);
  EXPECT_EQ(w.row_count(), 0u);
}

TEST(RunWriter, TwoThreadsShareOneStore) {
  TempDir dir;
  Store store(dir.file("a.db"));
  auto work = [&](int thread) {
    for (int r = 0; r < 10; ++r) {
      RunWriter w(paper_info(TraceLevel::kFull));
      w.info().label = fmt::format("thread={}", thread);
      for (int s = 0; s < 1000; ++s) {
        w.add_slot({.episode = 0, .cycle = 1 + s / 10, .slot = s % 10, .uav = 0});
      }
      w.commit(store);
    }
  };
  std::thread a(work, 0);
  std::thread b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(integer(store.query("SELECT count(*) FROM runs").rows[0][0]), 20);
  EXPECT_EQ(integer(store.query("SELECT count(*) FROM slots").rows[0][0]), 20'000);
  EXPECT_EQ(integer(store.query("SELECT count(DISTINCT run_id) FROM slots").rows[0][0]), 20);
}

}  // namespace
}  // namespace cosearch::analysis
