#include "analysis/merge.h"

#include <string>

#include <gtest/gtest.h>

#include "analysis/run_writer.h"
#include "des/error.h"
#include "tests/analysis/temp_dir.h"

namespace cosearch::analysis {
namespace {

using testing::TempDir;

std::int64_t count(Store& s, const std::string& sql) {
  const ResultTable t = s.query(sql);
  return std::get<std::int64_t>(t.rows.at(0).at(0));
}

// A run labelled `label` with `episodes` episodes of `cycles` cycles each (one cycle row per
// cycle and one train-curve row per episode), written to `store`.
std::int64_t write_run(Store& store, const std::string& label, int episodes, int cycles) {
  RunWriter w(RunInfo{.seed = 5, .spectrum_policy = "random", .search_policy = "greedy",
                      .episodes = episodes, .label = label, .uavs = 3});
  w.add_param("label", label);
  for (int e = 0; e < episodes; ++e) {
    w.add_episode({.episode = e, .cycles = cycles, .completed = true, .slots = 10 * cycles});
    for (int c = 1; c <= cycles; ++c) {
      w.add_cycle({.episode = e, .cycle = c, .coverage = double(c) / cycles});
    }
    w.add_train_episode({.task = "spectrum", .algo = "mappo", .episode = e, .reward = e + 0.5});
  }
  return w.commit(store);
}

// Destination with runs 1, 2 (a: 2 x 3 cycles, b: 1 x 4); part with runs 1, 2, 3 (c: 3 x 2,
// d: 1 x 1, e: 2 x 5). After the merge the part's runs are 3, 4, 5 in the same order, and
// every table holds the sum of both files' rows: runs 2 + 3 = 5; episodes 3 + 6 = 9;
// cycles (2*3 + 4) + (3*2 + 1 + 2*5) = 10 + 17 = 27; run_params 5; train_episodes 9.
TEST(MergeDatabase, KeepsEveryRowAndRemapsRunIds) {
  TempDir dir;
  Store dest(dir.file("dest.db"));
  write_run(dest, "a", 2, 3);
  write_run(dest, "b", 1, 4);
  {
    Store part(dir.file("part.db"));
    write_run(part, "c", 3, 2);
    write_run(part, "d", 1, 1);
    write_run(part, "e", 2, 5);
  }
  const MergeResult r = merge_database(dest, dir.file("part.db"));
  ASSERT_EQ(r.run_ids.size(), 3u);
  EXPECT_EQ(r.run_ids.at(1), 3);
  EXPECT_EQ(r.run_ids.at(2), 4);
  EXPECT_EQ(r.run_ids.at(3), 5);
  EXPECT_EQ(r.rows.at("cycles"), 17);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM runs"), 5);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM episodes"), 9);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM cycles"), 27);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM run_params"), 5);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM train_episodes"), 9);
  // Each row follows its run: run 5 is e (2 episodes x 5 cycles), its label param says so.
  EXPECT_EQ(count(dest, "SELECT count(*) FROM cycles WHERE run_id = 5"), 10);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM runs WHERE run_id = 5 AND label = 'e'"), 1);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM run_params WHERE run_id = 4 AND value = 'd'"), 1);
  // The destination's own runs are untouched: a keeps 2 x 3 cycles under id 1.
  EXPECT_EQ(count(dest, "SELECT count(*) FROM cycles WHERE run_id = 1"), 6);
  // Values travel too: the last cycle of every episode has coverage 1.
  EXPECT_EQ(count(dest, "SELECT count(*) FROM cycles WHERE coverage = 1.0"), 9);
  // The generated column still works on the copied rows.
  EXPECT_EQ(count(dest, "SELECT count(*) FROM episodes WHERE cycles_to_completion IS NOT NULL"),
            9);
  // A second merge of the same part appends three more runs: nothing is deduplicated.
  merge_database(dest, dir.file("part.db"));
  EXPECT_EQ(count(dest, "SELECT max(run_id) FROM runs"), 8);
}

TEST(MergeDatabase, WorkInTheTransactionCommitsWithTheRows) {
  TempDir dir;
  Store dest(dir.file("dest.db"));
  {
    Store part(dir.file("part.db"));
    write_run(part, "c", 1, 2);
  }
  EXPECT_THROW(merge_database(dest, dir.file("part.db"),
                              [](Connection&, const MergeResult&) {
                                throw std::runtime_error("recording the cell failed");
                              }),
               std::runtime_error);
  // Rolled back: not one row of the part is in the destination, which still works.
  EXPECT_EQ(count(dest, "SELECT count(*) FROM runs"), 0);
  EXPECT_EQ(count(dest, "SELECT count(*) FROM cycles"), 0);
  merge_database(dest, dir.file("part.db"));
  EXPECT_EQ(count(dest, "SELECT count(*) FROM cycles"), 2);
}

TEST(MergeDatabase, RefusesAFileThatIsNotAResultsDatabase) {
  TempDir dir;
  Store dest(dir.file("dest.db"));
  EXPECT_THROW(merge_database(dest, dir.file("missing.db")), InputError);
}

}  // namespace
}  // namespace cosearch::analysis
