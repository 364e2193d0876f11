// `cosearch sweep`: the cross product of scenario-key values x seeds, one run per cell and
// seed, in parallel on a Boost.Asio thread pool, each run committed as its own transaction.
#include <atomic>
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>

#include <unistd.h>

#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/merge.h"
#include "analysis/query.h"
#include "analysis/run_writer.h"
#include "analysis/store.h"
#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/interrupt.h"
#include "scenarios/cli/options.h"
#include "scenarios/cli/progress.h"
#include "scenarios/cluster/dispatch.h"
#include "scenarios/cluster/part_file.h"
#include "scenarios/config/scenario.h"
#include "scenarios/world/world.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {
namespace {

struct GridAxis {
  std::string key;
  std::vector<std::string> values;
};

GridAxis parse_axis(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("", "--grid", spec, "expected KEY=V1,V2,... (for example jammer.count=0,1,2)");
  }
  GridAxis a{spec.substr(0, eq), {}};
  std::string v;
  for (char c : spec.substr(eq + 1) + ",") {
    if (c == ',') {
      if (v.empty()) throw InputError("", "--grid", spec, "empty value in the list");
      a.values.push_back(v);
      v.clear();
    } else if (c != ' ') {
      v += c;
    }
  }
  return a;
}

struct Cell {
  std::string label;
  std::vector<Override> assignment;
};

struct CellTotals {
  double runs = 0, throughput = 0, genie = 0, upload = 0, cycles = 0, completed = 0, coverage = 0;

  CellTotals& operator+=(const CellTotals& o) {
    runs += o.runs;
    throughput += o.throughput;
    genie += o.genie;
    upload += o.upload;
    cycles += o.cycles;
    completed += o.completed;
    coverage += o.coverage;
    return *this;
  }
  // As sent between MPI ranks (cluster::CellResult::figures).
  std::vector<double> figures() const {
    return {runs, throughput, genie, upload, cycles, completed, coverage};
  }
  void add(const std::vector<double>& f) {
    double* x[] = {&runs, &throughput, &genie, &upload, &cycles, &completed, &coverage};
    for (std::size_t i = 0; i < 7 && i < f.size(); ++i) *x[i] += f[i];
  }
};

// One run of the sweep: a grid cell with one seed, its scenario resolved and validated.
struct Job {
  std::size_t cell;
  Scenario scenario;
};

// The cross product of the --grid axes, in the order given (the last axis varies fastest).
std::vector<Cell> grid_cells(const std::vector<std::string>& grids) {
  std::vector<GridAxis> axes;
  axes.reserve(grids.size());
  for (const std::string& g : grids) axes.push_back(parse_axis(g));
  std::vector<Cell> cells{Cell{}};
  for (const GridAxis& a : axes) {
    std::vector<Cell> next;
    for (const Cell& c : cells) {
      for (const std::string& v : a.values) {
        Cell n = c;
        n.label += fmt::format("{}{}={}", n.label.empty() ? "" : ",", a.key, v);
        n.assignment.push_back({a.key, v});
        next.push_back(std::move(n));
      }
    }
    cells = std::move(next);
  }
  return cells;
}

// What every run of one sweep shares.
struct Sweep {
  const std::vector<Cell>& cells;
  analysis::Store* store;  // null on an MPI worker rank: rank 0 alone writes
  std::string batch;
  int jobs;
  // SIGINT and SIGTERM stop every job at its next check; the runs in flight are recorded as
  // interrupted, the ones done stay. A job's error raises it too, to stop the others.
  InterruptGuard& interrupt;
  std::mutex mu;  // guards totals, done's progress line and first_error
  std::vector<CellTotals> totals;
  std::atomic<std::size_t> done{0};
  std::exception_ptr first_error;  // rethrown as it came, so main gives it its exit status
  std::string first_failure;       // a run that failed on an MPI rank
  Progress& progress;
};

// Runs one job's episodes into `into` as one run, adding them to `t`; false when a signal
// stopped it (the run is then abandoned as interrupted).
bool run_one(const Job& job, const Sweep& sweep, analysis::Store& into, CellTotals& t) {
  const Scenario& sc = job.scenario;
  World world(sc, sc.run.spectrum, sc.run.search);
  analysis::RunInfo info = make_run_info(sc, "sweep", sc.run.spectrum, sc.run.search);
  info.batch = sweep.batch;
  info.label = sweep.cells[job.cell].label;
  info.threads = sweep.jobs;
  analysis::RunWriter writer(std::move(info));
  for (const Override& o : sweep.cells[job.cell].assignment) writer.add_param(o.key, o.value);
  for (int e = 0; e < sc.run.episodes; ++e) {
    EpisodeStats st;
    if (!world.run_episode(e, &writer, st, &sweep.interrupt.flag())) break;
    t.throughput += st.mean_sum_rate_bps() / 1e6;
    t.genie += st.genie_fraction();
    t.upload += st.upload_success();
    t.cycles += double(st.search.cycles);
    t.completed += st.search.cycles_to_completion ? 1 : 0;
    t.coverage += st.search.final_coverage;
    t.runs += 1;
  }
  if (sweep.interrupt.requested()) {
    writer.abandon(into, analysis::RunStatus::kInterrupted, "interrupted by a signal");
    return false;
  }
  writer.commit(into);
  return true;
}

// One job on the thread pool, committed to the sweep's database.
void run_job(const Job& job, Sweep& sweep) {
  if (sweep.interrupt.requested()) return;
  try {
    CellTotals t;
    if (!run_one(job, sweep, *sweep.store, t)) return;
    std::lock_guard lock(sweep.mu);
    sweep.totals[job.cell] += t;
    sweep.progress.update(++sweep.done, sweep.cells[job.cell].label);
  } catch (const std::exception& e) {
    std::lock_guard lock(sweep.mu);
    if (!sweep.first_error) sweep.first_error = std::current_exception();
    sweep.interrupt.request();
  }
}

// The grid's jobs over MPI ranks (scenarios/cluster): each rank runs jobs into part databases,
// rank 0 merges them in grid order. Returns false on a worker rank (rank 0 reports).
bool run_over_mpi(const std::vector<Job>& work, Sweep& sweep, const std::string& db) {
  cluster::Grid grid;
  grid.cost_s.assign(work.size(), double(work.front().scenario.run.episodes));
  grid.jobs = sweep.jobs;
  grid.in_order = true;  // run ids in the order of a one-process run with --jobs 1
  grid.run = [&](std::size_t i) {
    cluster::CellResult r;
    cluster::PartFile part("sweep");
    CellTotals t;
    bool finished = false;
    {
      analysis::Store into(part.path());
      finished = run_one(work[i], sweep, into, t);
    }
    r.status = finished ? 0 : 130;
    r.message = finished ? "" : "interrupted by a signal";
    r.figures = t.figures();
    r.bytes = part.read();
    return r;
  };
  grid.take = [&](std::size_t i, cluster::CellResult& r) {
    cluster::PartFile part("sweep", r.bytes);
    analysis::merge_database(*sweep.store, part.path(),
                             [&](analysis::Connection& conn, const analysis::MergeResult& m) {
      // One batch for the whole sweep, as in one process (each rank named its own).
      analysis::Statement& st = conn.cached("UPDATE runs SET batch = ? WHERE run_id = ?");
      for (const auto& [from, to] : m.run_ids) {
        st.bind_text(1, sweep.batch);
        st.bind_int(2, to);
        st.run();
      }
    });
    sweep.totals[work[i].cell].add(r.figures);
    sweep.progress.update(++sweep.done, sweep.cells[work[i].cell].label);
    return true;
  };
  grid.on_failed = [&](std::size_t i, const std::string& why) {
    if (sweep.first_failure.empty() && !sweep.interrupt.requested()) {
      sweep.first_failure = fmt::format("{} (seed {}): {}", sweep.cells[work[i].cell].label,
                                      work[i].scenario.run.seed, why);
    }
  };
  grid.stop = [&sweep] { return sweep.interrupt.requested(); };
  const cluster::Outcome o = cluster::run(grid);
  if (!o.root) return false;
  if (o.lost_ranks > 0 || o.failed > 0) {
    fmt::print(stderr, "\nsweep over {} ranks: {} ranks lost, {} runs handed out again, {} "
                       "runs failed (not in {})\n", o.ranks, o.lost_ranks, o.rerun, o.failed, db);
  }
  if (o.failed > 0 && !sweep.interrupt.requested()) {
    sweep.progress.finish("failed");
    throw std::runtime_error(fmt::format("{} of {} runs failed, {} committed to {}; first: {}",
                                         o.failed, work.size(), o.done, db, sweep.first_failure));
  }
  return true;
}

// The per-cell means over every episode of the cell's runs.
analysis::ResultTable sweep_table(const std::vector<Cell>& cells,
                                  const std::vector<CellTotals>& totals, int episodes_per_run) {
  analysis::ResultTable t;
  t.columns = {"cell",           "runs",   "throughput_mbps", "genie_fraction",
               "upload_success", "cycles", "completed",       "coverage"};
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const CellTotals& x = totals[c];
    const double n = x.runs > 0 ? x.runs : 1;
    t.rows.push_back({cells[c].label.empty() ? std::string("(all)") : cells[c].label,
                      static_cast<std::int64_t>(x.runs / std::max(1, episodes_per_run)),
                      x.throughput / n, x.genie / n, x.upload / n, x.cycles / n, x.completed / n,
                      x.coverage / n});
  }
  return t;
}

}  // namespace

int cmd_sweep(const std::vector<std::string>& args) {
  std::vector<std::string> grids;
  std::string spectrum, search, db = "results.db";
  int seeds = 1, jobs = 2, episodes = 0;
  std::uint64_t first_seed = 1;
  bool json = false, quiet = false;
  po::options_description desc(
      "cosearch sweep [SCENARIO] --grid KEY=V1,V2,... [--grid ...] [options] [--section.key=value]\n\n"
      "Runs every combination of the grid values, for each of --seeds seeds, one run each.\n\n"
      "options");
  desc.add_options()("help,h", "show this help")(
      "grid", po::value(&grids)->composing(), "a scenario key and its values, KEY=V1,V2,...")(
      "seeds", po::value(&seeds)->default_value(seeds), "seeds per grid cell")(
      "first-seed", po::value(&first_seed)->default_value(first_seed), "seeds run first-seed, first-seed+1, ...")(
      "jobs,j", po::value(&jobs)->default_value(jobs), "runs in parallel")(
      "episodes", po::value(&episodes), "episodes per run (default: run.episodes)")(
      "spectrum", po::value(&spectrum), "channel policy (default: run.spectrum)")(
      "search", po::value(&search), "search policy (default: run.search)")(
      "db", po::value(&db)->default_value(db), "results database (SQLite)")(
      "json", po::bool_switch(&json), "one JSON object per grid cell on stdout")(
      "quiet,q", po::bool_switch(&quiet), "no progress on stderr");
  ParsedCommand cmd = parse_command(args, desc, {"scenario"});
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (seeds < 1) throw InputError("", "--seeds", std::to_string(seeds), "must be at least 1");
  if (jobs < 1) throw InputError("", "--jobs", std::to_string(jobs), "must be at least 1");
  const std::string path = cmd.positional.empty() ? std::string() : cmd.positional[0];
  const std::vector<Cell> cells = grid_cells(grids);

  // Build and validate every scenario first: bad input fails before anything is written.
  std::vector<Job> work;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (int k = 0; k < seeds; ++k) {
      std::vector<Override> ov = cmd.overrides;
      for (const Override& o : cells[c].assignment) ov.push_back(o);
      ov.push_back({"run.seed", std::to_string(first_seed + static_cast<std::uint64_t>(k))});
      if (cmd.vm.count("episodes")) ov.push_back({"run.episodes", std::to_string(episodes)});
      if (cmd.vm.count("spectrum")) ov.push_back({"run.spectrum", spectrum});
      if (cmd.vm.count("search")) ov.push_back({"run.search", search});
      work.push_back(Job{c, path.empty() ? Scenario::defaults(ov) : Scenario::load(path, ov)});
    }
  }
  { World probe(work.front().scenario, work.front().scenario.run.spectrum, work.front().scenario.run.search); }

  // Under mpirun, rank 0 alone opens and writes the database (scenarios/cluster).
  const bool over_mpi = cluster::use_mpi();
  std::optional<analysis::Store> store;
  if (!over_mpi || cluster::place_from_env().rank == 0) store.emplace(db);
  Progress progress("sweep", work.size(), "runs");
  progress.set_enabled(!quiet && store.has_value());
  InterruptGuard interrupt;
  Sweep sweep{.cells = cells,
              .store = store ? &*store : nullptr,
              .batch = fmt::format("sweep-{}-{}", analysis::utc_now_iso(), getpid()),
              .jobs = jobs,
              .interrupt = interrupt,
              .mu{},
              .totals = std::vector<CellTotals>(cells.size()),
              .done{0},
              .first_error{},
              .first_failure{},
              .progress = progress};
  if (over_mpi) {
    if (!run_over_mpi(work, sweep, db)) return 0;  // a worker rank: rank 0 reports
  } else {
    boost::asio::thread_pool pool(static_cast<std::size_t>(jobs));
    for (const Job& job : work) {
      boost::asio::post(pool, [&sweep, &job = job] { run_job(job, sweep); });
    }
    pool.join();
  }
  if (sweep.first_error) std::rethrow_exception(sweep.first_error);
  if (interrupt.requested()) {
    progress.finish("interrupted");
    fmt::print(stderr, "interrupted: {} of {} runs committed to {}\n", sweep.done.load(),
               work.size(), db);
    return kInterruptedExitCode;
  }
  progress.finish();

  const analysis::ResultTable t =
      sweep_table(cells, sweep.totals, work.front().scenario.run.episodes);
  std::fputs(analysis::format_result(t, json ? analysis::OutputFormat::kJson
                                             : analysis::OutputFormat::kTable).c_str(), stdout);
  fmt::print(stderr, "results: {} runs of batch {} in {} (cosearch query {} sweep_summary)\n",
             work.size(), sweep.batch, db, db);
  return 0;
}

}  // namespace cosearch::scenarios
