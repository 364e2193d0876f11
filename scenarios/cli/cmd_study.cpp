// `cosearch study STUDY.ini --db study.db`: a grid of training runs and the evaluations of
// their checkpoints, each cell a child `cosearch train`/`cosearch run`, merged into one
// database by this process (the single writer). Resumable; docs/STUDY.md.
#include <atomic>
#include <cstdio>
#include <iostream>
#include <optional>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/interrupt.h"
#include "scenarios/cluster/dispatch.h"
#include "scenarios/cluster/study_mpi.h"
#include "scenarios/cli/options.h"
#include "scenarios/study/runner.h"
#include "scenarios/study/study_file.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {
namespace {


}  // namespace

int cmd_study(const std::vector<std::string>& args) {
  std::string db = "study.db", work, shard;
  int jobs = 2;
  bool quiet = false, list = false;
  po::options_description desc(
      "cosearch study STUDY.ini [options]\n\n"
      "Runs a study: the training cells and evaluation cells its file lists (docs/STUDY.md),\n"
      "in parallel, each all-or-nothing, into one database. A study stopped or killed and run\n"
      "again skips the cells that finished.\n\noptions");
  desc.add_options()("help,h", "show this help")(
      "db", po::value(&db)->default_value(db), "study database (SQLite)")(
      "jobs,j", po::value(&jobs)->default_value(jobs), "cells in parallel")(
      "work", po::value(&work), "checkpoints, logs and part databases (default: DB.cells)")(
      "shard", po::value(&shard), "run only the I-th of N shards, I/N (0 <= I < N; docs/STUDY.md)")(
      "list", po::bool_switch(&list), "print the cells (key, expected seconds) and exit")(
      "quiet,q", po::bool_switch(&quiet), "no progress on stderr");
  ParsedCommand cmd = parse_command(args, desc, {"study"}, /*allow_overrides=*/false);
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (cmd.positional.empty()) throw InputError("", "study", "", "expected a study file (STUDY.ini)");
  if (jobs < 1) throw InputError("", "--jobs", std::to_string(jobs), "must be at least 1");
  if (work.empty()) work = db + ".cells";
  const study::Plan plan = study::load_plan(cmd.positional[0], work);
  std::vector<char> include;
  if (!shard.empty()) {
    int i = -1, n = 0;
    char tail = 0;
    if (std::sscanf(shard.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n) {
      throw InputError("", "--shard", shard, "expected I/N with 0 <= I < N (e.g. 3/64)");
    }
    const std::vector<int> of = study::shard_cells(plan, n);
    for (int s : of) include.push_back(s == i ? 1 : 0);
  }
  if (list) {
    double total = 0;
    for (std::size_t k = 0; k < plan.cells.size(); ++k) {
      if (!include.empty() && include[k] == 0) continue;
      fmt::print("{:<8.1f} {}\n", plan.cells[k].cost_s, plan.cells[k].key);
      total += plan.cells[k].cost_s;
    }
    fmt::print(stderr, "{} cells, about {:.0f} s of work on one core\n", plan.cells.size(), total);
    return 0;
  }
  // Each cell runs this very program (/proc/self/exe), even if the file is rebuilt meanwhile.
  const std::string self = "/proc/self/exe";

  study::RunSummary s;
  {
    // SIGINT/SIGTERM: no new cell starts, running ones are stopped and discarded.
    const InterruptGuard interrupt;
    const study::RunOptions options{.db = db,
                                    .program = self,
                                    .jobs = jobs,
                                    .quiet = quiet,
                                    .include = include,
                                    .assume_done = {},
                                    .stop = &interrupt.flag()};
    if (cluster::use_mpi()) {  // under mpirun: the cells spread over the ranks
      const std::optional<study::RunSummary> root = cluster::run_study(plan, options);
      if (!root) return 0;  // a worker rank: rank 0 reports
      s = *root;
    } else {
      s = study::run_plan(plan, options);
    }
  }
  fmt::print(stderr,
             "study {}: {} cells: {} done before, {} ran now, {} failed, {} not started (a "
             "checkpoint failed), {} stopped, {} left for other shards; {:.1f} s\n",
             plan.path, s.cells, s.skipped, s.ran, s.failed, s.blocked, s.discarded, s.elsewhere,
             s.wall_s);
  fmt::print(stderr, "results: {} (cosearch query {} study_runs; cosearch report {} --out DIR); "
                     "checkpoints and logs: {}\n",
             db, db, db, work);
  if (s.interrupted) {
    fmt::print(stderr, "interrupted: finished cells are kept; run the same command to resume\n");
    return kInterruptedExitCode;
  }
  return s.failed + s.blocked > 0 ? 1 : 0;
}

}  // namespace cosearch::scenarios
