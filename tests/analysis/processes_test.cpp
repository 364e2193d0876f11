// Several processes on one results file: a writer killed in the middle of its transaction
// leaves no trace, and two writers at once both succeed (SQLite's locks plus the busy
// timeout make the second wait).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "analysis/run_writer.h"
#include "tests/analysis/temp_dir.h"

namespace cosearch::analysis {
namespace {

using testing::TempDir;

std::int64_t count(Store& s, const std::string& sql) {
  return std::get<std::int64_t>(s.query(sql).rows.at(0).at(0));
}

RunInfo full_info(std::string label) {
  return RunInfo{.spectrum_policy = "random",
                 .search_policy = "lawnmower",
                 .trace_level = TraceLevel::kFull,
                 .label = std::move(label),
                 .uavs = 3,
                 .slots_per_cycle = 10};
}

void add_slots(RunWriter& w, int n) {
  for (int s = 0; s < n; ++s) {
    w.add_slot({.episode = 0,
                .cycle = 1 + s / 30,
                .slot = (s / 3) % 10,
                .uav = s % 3,
                .channel = s % 16,
                .rate_bps = 1e6});
  }
}

TEST(Processes, KilledWriterLeavesNoPartialRun) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  {
    Store store(path);
    RunWriter before(full_info("before"));
    add_slots(before, 300);
    before.commit(store);
  }
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipe_fd[0]);
    try {
      Store store(path);
      RunWriter w(full_info("killed"));
      add_slots(w, 200'000);
      // The first progress report comes after kProgressRows rows inside the transaction:
      // tell the parent, then wait there to be killed.
      w.commit(store, [&](std::size_t) {
        const char byte = 'x';
        if (write(pipe_fd[1], &byte, 1) != 1) _exit(3);
        for (;;) pause();
      });
    } catch (...) {
      _exit(2);
    }
    _exit(0);
  }
  close(pipe_fd[1]);
  char byte = 0;
  ASSERT_EQ(read(pipe_fd[0], &byte, 1), 1) << "child never reached the middle of its commit";
  close(pipe_fd[0]);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  Store store(path);
  EXPECT_EQ(std::get<std::string>(store.query("PRAGMA integrity_check").rows.at(0).at(0)), "ok");
  EXPECT_EQ(count(store, "SELECT count(*) FROM runs"), 1);
  EXPECT_EQ(count(store, "SELECT count(*) FROM runs WHERE label = 'killed'"), 0);
  EXPECT_EQ(count(store, "SELECT count(*) FROM slots"), 300);
  // And the file takes new runs afterwards.
  RunWriter after(full_info("after"));
  add_slots(after, 30);
  after.commit(store);
  EXPECT_EQ(count(store, "SELECT count(*) FROM slots"), 330);
}

TEST(Processes, TwoWritersOnOneNewFileBothSucceed) {
  TempDir dir;
  const std::string path = dir.file("shared.db");  // does not exist yet: both race to create it
  constexpr int kRunsPerWriter = 8;
  constexpr int kSlotsPerRun = 20'000;
  int go[2];
  ASSERT_EQ(pipe(go), 0);
  pid_t children[2];
  for (int c = 0; c < 2; ++c) {
    children[c] = fork();
    ASSERT_GE(children[c], 0);
    if (children[c] == 0) {
      close(go[1]);
      char byte;
      if (read(go[0], &byte, 1) != 0) _exit(4);  // start together when the parent closes it
      try {
        Store store(path);
        for (int r = 0; r < kRunsPerWriter; ++r) {
          RunWriter w(full_info(fmt::format("writer={}", c)));
          add_slots(w, kSlotsPerRun);
          w.commit(store);
        }
      } catch (const std::exception& e) {
        fprintf(stderr, "writer %d: %s\n", c, e.what());
        _exit(2);
      }
      _exit(0);
    }
  }
  close(go[0]);
  close(go[1]);
  for (pid_t child : children) {
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  }
  Store store(path);
  EXPECT_EQ(std::get<std::string>(store.query("PRAGMA integrity_check").rows.at(0).at(0)), "ok");
  EXPECT_EQ(count(store, "SELECT count(*) FROM runs"), 2 * kRunsPerWriter);
  EXPECT_EQ(count(store, "SELECT count(*) FROM slots"), 2 * kRunsPerWriter * kSlotsPerRun);
  EXPECT_EQ(count(store, "SELECT count(*) FROM runs WHERE label = 'writer=1'"), kRunsPerWriter);
  // No run lost rows to the other: each has exactly its own.
  EXPECT_EQ(count(store,
                  "SELECT count(*) FROM (SELECT run_id FROM slots GROUP BY run_id "
                  "HAVING count(*) = 20000)"),
            2 * kRunsPerWriter);
}

}  // namespace
}  // namespace cosearch::analysis
