// `cosearch sweep`: the cross product of scenario-key values x seeds, one run per cell and
// seed, in parallel on a Boost.Asio thread pool, each run committed as its own transaction.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>

#include <unistd.h>

#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/query.h"
#include "analysis/run_writer.h"
#include "analysis/store.h"
#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/options.h"
#include "scenarios/cli/progress.h"
#include "scenarios/config/scenario.h"
#include "scenarios/world/world.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_sweep_interrupt(int) { g_stop.store(true); }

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
  analysis::Store& store;
  std::string batch;
  int jobs;
  std::mutex mu;  // guards totals, done's progress line and first_error
  std::vector<CellTotals> totals;
  std::atomic<std::size_t> done{0};
  std::string first_error;
  Progress& progress;
};

// Runs one job's episodes and commits them as one run; a signal abandons it as interrupted.
void run_job(const Job& job, Sweep& sweep) {
  if (g_stop.load()) return;
  const Scenario& sc = job.scenario;
  try {
    World world(sc, sc.run.spectrum, sc.run.search);
    analysis::RunInfo info = make_run_info(sc, "sweep", sc.run.spectrum, sc.run.search);
    info.batch = sweep.batch;
    info.label = sweep.cells[job.cell].label;
    info.threads = sweep.jobs;
    analysis::RunWriter writer(std::move(info));
    for (const Override& o : sweep.cells[job.cell].assignment) writer.add_param(o.key, o.value);
    CellTotals t;
    for (int e = 0; e < sc.run.episodes; ++e) {
      EpisodeStats st;
      if (!world.run_episode(e, &writer, st, &g_stop)) break;
      t.throughput += st.mean_sum_rate_bps() / 1e6;
      t.genie += st.genie_fraction();
      t.upload += st.upload_success();
      t.cycles += double(st.search.cycles);
      t.completed += st.search.cycles_to_completion ? 1 : 0;
      t.coverage += st.search.final_coverage;
      t.runs += 1;
    }
    if (g_stop.load()) {
      writer.abandon(sweep.store, analysis::RunStatus::kInterrupted, "interrupted by a signal");
      return;
    }
    writer.commit(sweep.store);
    std::lock_guard lock(sweep.mu);
    sweep.totals[job.cell] += t;
    sweep.progress.update(++sweep.done, sweep.cells[job.cell].label);
  } catch (const std::exception& e) {
    std::lock_guard lock(sweep.mu);
    if (sweep.first_error.empty()) sweep.first_error = e.what();
    g_stop.store(true);
  }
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

  analysis::Store store(db);
  Progress progress("sweep", work.size(), "runs");
  progress.set_enabled(!quiet);
  Sweep sweep{.cells = cells,
              .store = store,
              .batch = fmt::format("sweep-{}-{}", analysis::utc_now_iso(), getpid()),
              .jobs = jobs,
              .mu{},
              .totals = std::vector<CellTotals>(cells.size()),
              .done{0},
              .first_error{},
              .progress = progress};
  g_stop.store(false);
  auto old_int = std::signal(SIGINT, on_sweep_interrupt);
  {
    boost::asio::thread_pool pool(static_cast<std::size_t>(jobs));
    for (const Job& job : work) {
      boost::asio::post(pool, [&sweep, &job = job] { run_job(job, sweep); });
    }
    pool.join();
  }
  std::signal(SIGINT, old_int);
  if (!sweep.first_error.empty()) throw std::runtime_error(sweep.first_error);
  if (g_stop.load()) {
    progress.finish("interrupted");
    fmt::print(stderr, "interrupted: {} of {} runs committed to {}\n", sweep.done.load(),
               work.size(), db);
    return 130;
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
