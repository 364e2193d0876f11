#include "analysis/query.h"

#include <algorithm>
#include <filesystem>
#include <iterator>

#include <gtest/gtest.h>

#include "analysis/run_writer.h"
#include "analysis/schema.h"
#include "des/error.h"
#include "tests/analysis/temp_dir.h"

namespace cosearch::analysis {
namespace {

using testing::TempDir;

ResultTable small_table() {
  return ResultTable{
      .columns = {"run_id", "name", "rate"},
      .rows = {{std::int64_t{1}, std::string("a"), 0.5},
               {std::int64_t{12}, std::monostate{}, 1234.5},
               {std::int64_t{3}, std::string("x,\"y\""), 21.0 / 34.0}},
  };
}

TEST(FormatResult, TableAlignsNumbersRightAndTextLeft) {
  EXPECT_EQ(format_result(small_table(), OutputFormat::kTable),
            "run_id  name       rate\n"
            "------  -----  --------\n"
            "     1  a           0.5\n"
            "    12  NULL     1234.5\n"
            "     3  x,\"y\"  0.617647\n");
}

TEST(FormatResult, CsvQuotesFieldsAndLeavesNullEmpty) {
  EXPECT_EQ(format_result(small_table(), OutputFormat::kCsv),
            "run_id,name,rate\n"
            "1,a,0.5\n"
            "12,,1234.5\n"
            "3,\"x,\"\"y\"\"\",0.6176470588235294\n");
}

TEST(FormatResult, JsonLinesHaveOneObjectPerRow) {
  EXPECT_EQ(format_result(small_table(), OutputFormat::kJson),
            "{\"run_id\":1,\"name\":\"a\",\"rate\":0.5}\n"
            "{\"run_id\":12,\"name\":null,\"rate\":1234.5}\n"
            "{\"run_id\":3,\"name\":\"x,\\\"y\\\"\",\"rate\":0.6176470588235294}\n");
}

TEST(FormatResult, EmptyResultStillPrintsTheHeader) {
  const ResultTable t{.columns = {"run_id", "episode"}, .rows = {}};
  EXPECT_EQ(format_result(t, OutputFormat::kTable), "run_id  episode\n------  -------\n");
  EXPECT_EQ(format_result(t, OutputFormat::kCsv), "run_id,episode\n");
  EXPECT_EQ(format_result(t, OutputFormat::kJson), "");
}

TEST(ReadView, UnknownViewListsTheViews) {
  TempDir dir;
  Store store(dir.file("a.db"));
  try {
    read_view(store, "thruput");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("view = \"thruput\""), std::string::npos) << msg;
    EXPECT_NE(msg.find("throughput, coverage_curve, search_steps"), std::string::npos) << msg;
  }
}

TEST(ReadView, FiltersByRunAndLimits) {
  TempDir dir;
  Store store(dir.file("a.db"));
  std::int64_t ids[2];
  for (std::int64_t& id : ids) {
    RunWriter w(RunInfo{});
    for (int e = 0; e < 3; ++e) w.add_episode({.episode = e, .slots = 10});
    id = w.commit(store);
  }
  EXPECT_EQ(read_view(store, "search_steps").rows.size(), 6u);
  EXPECT_EQ(read_view(store, "search_steps", ids[1]).rows.size(), 3u);
  EXPECT_EQ(read_view(store, "search_steps", ids[1], 2).rows.size(), 2u);
  // sweep_summary groups runs: it has no run_id to filter on.
  EXPECT_THROW(read_view(store, "sweep_summary", ids[1]), InputError);
}

// Every shipped query file is one SELECT that runs on a database of every kind of row.
TEST(QueryFiles, EveryShippedQueryRuns) {
  TempDir dir;
  Store store(dir.file("a.db"));
  // One single run and one run of a sweep batch, each with every kind of row.
  for (const char* batch : {"", "sweep-1"}) {
    RunInfo info{.spectrum_policy = "genie",
                 .search_policy = "greedy",
                 .trace_level = TraceLevel::kFull,
                 .batch = batch,
                 .label = "jammer.count=2",
                 .uavs = 1,
                 .channels = 4,
                 .jammers = 2,
                 .grid_x = 2,
                 .grid_y = 2,
                 .slots_per_cycle = 2};
    RunWriter w(info);
    w.add_param("jammer.count", "2");
    w.add_param("jammer.phase", "random");
    w.add_episode({.episode = 0,
                   .cycles = 2,
                   .completed = true,
                   .initial_coverage = 0.5,
                   .final_coverage = 1,
                   .slots = 4,
                   .mean_sum_rate_bps = 1e6,
                   .genie_sum_rate_bps = 2e6});
    for (int k = 1; k <= 2; ++k) {
      w.add_cycle({.episode = 0, .cycle = k, .coverage = 0.5 + 0.25 * k});
      w.add_uav_cycle({.episode = 0, .cycle = k, .uav = 0, .x = k - 1, .y = 0});
      for (int s = 0; s < 2; ++s) {
        w.add_slot({.episode = 0, .cycle = k, .slot = s, .uav = 0, .channel = s});
        w.add_jammer_slot({.episode = 0, .cycle = k, .slot = s, .jammer = 0, .channel = 3});
      }
    }
    w.add_target({.episode = 0, .target = 0, .x = 1, .y = 1, .found = true});
    const double p[] = {0.05, 0.05, 0.05, 0.5};
    w.add_tpm(0, TpmStage::kInitial, 2, 2, p);
    w.add_tpm(0, TpmStage::kFinal, 2, 2, p);
    w.add_train_episode({.task = "spectrum", .algo = "mappo", .episode = 0, .reward = 1});
    w.commit(store);
  }

  const std::filesystem::path queries =
      std::filesystem::path(COSEARCH_SOURCE_DIR) / "analysis" / "queries";
  constexpr std::string_view kStoreQueries[] = {"channel_choices",
                                                "channel_grid",
                                                "coverage_curves",
                                                "cycles_vs_jammers",
                                                "final_tpm",
                                                "initial_tpm",
                                                "run_table",
                                                "sweep_table",
                                                "target_layout",
                                                "throughput_by_policy",
                                                "throughput_vs_jammers",
                                                "training_curves",
                                                "trajectories"};
  std::size_t files = 0, own = 0;
  for (const auto& entry : std::filesystem::directory_iterator(queries)) {
    if (entry.path().extension() != ".sql") continue;
    ++files;
    ResultTable t;
    EXPECT_NO_THROW(t = read_query_file(store, entry.path().string())) << entry.path();
    // The files of this store's own figures must find their rows in this database.
    const std::string stem = entry.path().stem().string();
    if (std::find(std::begin(kStoreQueries), std::end(kStoreQueries), stem) !=
        std::end(kStoreQueries)) {
      ++own;
      EXPECT_FALSE(t.rows.empty()) << entry.path() << " gave no rows";
    }
  }
  EXPECT_EQ(own, std::size(kStoreQueries));
  EXPECT_GE(files, own);
}

TEST(QueryFiles, MissingFileIsInputError) {
  TempDir dir;
  Store store(dir.file("a.db"));
  EXPECT_THROW(read_query_file(store, dir.file("nope.sql")), InputError);
}

}  // namespace
}  // namespace cosearch::analysis
