// Four writer processes race to create and fill one new results file, 200 times in a row,
// while a fifth process reads it: every writer succeeds and every row lands, and the reader
// never sees a partial run. Before Connection::enable_wal retried the switch to WAL, about
// one new file in four failed with "database is locked [PRAGMA journal_mode = WAL]" with
// only two writers (issue 14). Labelled slow (about 20-40 s here); CI runs it.
#include <chrono>
#include <signal.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "analysis/run_writer.h"
#include "des/error.h"
#include "tests/analysis/temp_dir.h"

namespace cosearch::analysis {
namespace {

using testing::TempDir;

constexpr int kWriters = 4;
constexpr int kRunsPerWriter = 2;
constexpr int kSlotsPerRun = 300;
constexpr int kIterations = 200;

std::int64_t count(Store& s, const std::string& sql) {
  return std::get<std::int64_t>(s.query(sql).rows.at(0).at(0));
}

void write_runs(const std::string& path, int writer) {
  Store store(path);
  for (int r = 0; r < kRunsPerWriter; ++r) {
    RunWriter w(RunInfo{.spectrum_policy = "random",
                        .search_policy = "lawnmower",
                        .trace_level = TraceLevel::kFull,
                        .label = fmt::format("writer={}", writer),
                        .uavs = 3,
                        .slots_per_cycle = 10});
    for (int s = 0; s < kSlotsPerRun; ++s) {
      w.add_slot({.episode = 0,
                  .cycle = 1 + s / 30,
                  .slot = (s / 3) % 10,
                  .uav = s % 3,
                  .channel = s % 16,
                  .rate_bps = 1e6});
    }
    w.commit(store);
  }
}

// Exit codes: 0 saw every run, 5 saw a partial run or a shrinking count, 6 timed out.
[[noreturn]] void read_until_complete(const std::string& path) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::int64_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    try {
      Store store(path, {.read_only = true});
      for (;;) {
        // One statement, so one snapshot: the slots must be whole runs' worth.
        const ResultTable t =
            store.query("SELECT (SELECT count(*) FROM runs), (SELECT count(*) FROM slots)");
        const auto runs = std::get<std::int64_t>(t.rows.at(0).at(0));
        const auto slots = std::get<std::int64_t>(t.rows.at(0).at(1));
        if (slots != runs * kSlotsPerRun || runs < seen) {
          fprintf(stderr, "reader: %lld runs, %lld slots (had seen %lld runs)\n",
                  static_cast<long long>(runs), static_cast<long long>(slots),
                  static_cast<long long>(seen));
          _exit(5);
        }
        seen = runs;
        if (runs == kWriters * kRunsPerWriter) _exit(0);
        if (std::chrono::steady_clock::now() >= deadline) _exit(6);
      }
    } catch (const InputError&) {
      // Not created yet (missing or still empty): look again.
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } catch (const std::exception& e) {
      fprintf(stderr, "reader: %s\n", e.what());
      _exit(7);
    }
  }
  _exit(6);
}

TEST(ProcessesStress, FourWritersOnANewFileLoseNothingTwoHundredTimes) {
  TempDir dir;
  for (int it = 0; it < kIterations; ++it) {
    const std::string path = dir.file(fmt::format("new-{}.db", it));
    int go[2];
    ASSERT_EQ(pipe(go), 0);
    pid_t children[kWriters + 1];
    for (int c = 0; c <= kWriters; ++c) {
      children[c] = fork();
      ASSERT_GE(children[c], 0);
      if (children[c] == 0) {
        close(go[1]);
        char byte;
        if (read(go[0], &byte, 1) != 0) _exit(4);  // all start when the parent closes it
        if (c == kWriters) read_until_complete(path);
        try {
          write_runs(path, c);
        } catch (const std::exception& e) {
          fprintf(stderr, "writer %d: %s\n", c, e.what());
          _exit(2);
        }
        _exit(0);
      }
    }
    close(go[0]);
    close(go[1]);
    int failures = 0;
    for (int c = 0; c <= kWriters; ++c) {
      int status = 0;
      ASSERT_EQ(waitpid(children[c], &status, 0), children[c]);
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      EXPECT_TRUE(ok) << "iteration " << it << ": " << (c == kWriters ? "reader" : "writer ")
                      << (c == kWriters ? "" : std::to_string(c)) << " exited with status "
                      << status;
      failures += ok ? 0 : 1;
    }
    Store store(path);
    EXPECT_EQ(std::get<std::string>(store.query("PRAGMA integrity_check").rows.at(0).at(0)), "ok");
    EXPECT_EQ(count(store, "SELECT count(*) FROM runs"), kWriters * kRunsPerWriter);
    EXPECT_EQ(count(store, "SELECT count(*) FROM slots"), kWriters * kRunsPerWriter * kSlotsPerRun);
    EXPECT_EQ(
        count(store, fmt::format("SELECT count(*) FROM (SELECT run_id FROM slots GROUP BY run_id "
                                 "HAVING count(*) = {})",
                                 kSlotsPerRun)),
        kWriters * kRunsPerWriter);
    ASSERT_EQ(failures, 0) << "stopping at iteration " << it;
  }
}

}  // namespace
}  // namespace cosearch::analysis
