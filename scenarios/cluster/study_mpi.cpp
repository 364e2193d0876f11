#include "scenarios/cluster/study_mpi.h"

#include <chrono>
#include <cstdio>
#include <set>

#include <fmt/format.h>

#include "analysis/merge.h"
#include "analysis/store.h"
#include "scenarios/cluster/dispatch.h"
#include "scenarios/cluster/part_file.h"

namespace cosearch::scenarios::cluster {

std::optional<study::RunSummary> run_study(const study::Plan& plan,
                                           const study::RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = plan.cells.size();
  const bool root = place_from_env().rank == 0;
  std::optional<analysis::Store> store;
  Grid grid;
  grid.jobs = options.jobs;
  grid.todo = options.include;
  grid.done_before.assign(n, 0);
  grid.deps.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    grid.cost_s.push_back(plan.cells[i].cost_s);
    grid.deps[i] = plan.cells[i].deps;
  }
  study::RunSummary sum;
  sum.cells = static_cast<int>(n);
  if (root) {
    store.emplace(options.db);
    std::set<std::string> recorded;
    for (const auto& row : store->query("SELECT cell FROM study_cells").rows) {
      recorded.insert(std::get<std::string>(row.at(0)));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (recorded.count(plan.cells[i].key) != 0) {
        grid.done_before[i] = 1;
        ++sum.skipped;
      } else if (!options.include.empty() && options.include[i] == 0) {
        ++sum.elsewhere;
      }
    }
  }
  // Any rank: the cell alone, through run_plan, into a one-cell study database.
  grid.run = [&](std::size_t i) {
    CellResult r;
    PartFile part("study");
    study::RunOptions one = options;
    one.db = part.path();
    one.jobs = 1;
    one.quiet = true;
    one.include.assign(n, 0);
    one.include[i] = 1;
    one.assume_done.assign(n, 0);
    for (std::size_t d : plan.cells[i].deps) one.assume_done[d] = 1;
    const study::RunSummary s = study::run_plan(plan, one);
    if (s.ran != 1) {
      r.status = 1;
      r.message = s.discarded > 0 ? "stopped by a signal" : "the cell failed (its log above)";
      return r;
    }
    r.bytes = part.read();
    return r;
  };
  int taken = 0;
  grid.take = [&](std::size_t i, CellResult& r) {
    PartFile part("study", r.bytes);
    analysis::merge_database(*store, part.path());
    ++taken;
    if (!options.quiet) {
      fmt::print(stderr, "study: {}/{} cells, {} recorded ({})\n", sum.skipped + taken, n,
                 plan.cells[i].label, i);
    }
    return true;
  };
  grid.on_failed = [&](std::size_t i, const std::string& why) {
    fmt::print(stderr, "study: cell {} failed: {}\n", plan.cells[i].label, why);
  };
  grid.stop = [&] { return options.stop != nullptr && options.stop->load(); };
  const Outcome o = run(grid);
  if (!o.root) return std::nullopt;
  sum.ran = o.done;
  sum.failed = o.failed;
  sum.blocked = o.blocked;
  sum.discarded = o.stopped ? o.not_started : 0;
  sum.interrupted = o.stopped;
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.lost_ranks > 0) {
    fmt::print(stderr, "study over {} ranks: {} ranks lost, {} cells handed out again\n", o.ranks,
               o.lost_ranks, o.rerun);
  }
  return sum;
}

}  // namespace cosearch::scenarios::cluster
