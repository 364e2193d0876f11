#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "scenarios/study/study_file.h"

namespace cosearch::scenarios::study {

/// How a study runs.
struct RunOptions {
  std::string db;       ///< the study database (the single writer is this process)
  std::string program;  ///< the `cosearch` binary each cell runs (/proc/self/exe)
  int jobs = 2;         ///< cells in parallel
  bool quiet = false;   ///< no progress line
  /// Which cells this run may start (empty: all): a shard of the study. The others count as
  /// left for another job.
  std::vector<char> include;
  /// Cells to count as done though the database has no row for them: empty, or 1 for each
  /// such cell (an MPI rank runs one cell whose checkpoints another rank trained).
  std::vector<char> assume_done;
  /// Set by a signal handler: no new cell starts, running ones are stopped and discarded.
  const std::atomic<bool>* stop = nullptr;
};

/// What a study run did.
struct RunSummary {
  int cells = 0;      ///< in the plan
  int skipped = 0;    ///< done before this run (resumed)
  int ran = 0;        ///< finished and merged by this run
  int failed = 0;     ///< exited non-zero (not recorded: a restart runs them again)
  int discarded = 0;  ///< stopped by a signal (not recorded)
  int blocked = 0;    ///< not started: a checkpoint they play failed to train
  int elsewhere = 0;  ///< not in this shard, or playing a checkpoint of another shard
  double wall_s = 0;
  bool interrupted = false;
};

/// Runs every cell of `plan` not yet recorded in `study_cells` of the database: each as a
/// child process writing its own part database in plan.work_dir, merged into the study
/// database in one transaction together with its `study_cells` row (so a cell is all or
/// nothing, and a study killed at any moment resumes where it was). Evaluation cells wait for
/// the training cells whose checkpoints they play. One progress line on stderr.
RunSummary run_plan(const Plan& plan, const RunOptions& options);

}  // namespace cosearch::scenarios::study
