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
};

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

  std::vector<GridAxis> axes;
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

  // Build and validate every scenario first: bad input fails before anything is written.
  struct Job {
    std::size_t cell;
    Scenario scenario;
  };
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
  const std::string batch = fmt::format("sweep-{}-{}", analysis::utc_now_iso(), getpid());
  std::mutex mu;
  std::vector<CellTotals> totals(cells.size());
  std::atomic<std::size_t> done{0};
  std::string first_error;
  Progress progress("sweep", work.size(), "runs");
  progress.set_enabled(!quiet);
  g_stop.store(false);
  auto old_int = std::signal(SIGINT, on_sweep_interrupt);
  {
    boost::asio::thread_pool pool(static_cast<std::size_t>(jobs));
    for (const Job& job : work) {
      boost::asio::post(pool, [&, &job = job] {
        if (g_stop.load()) return;
        const Scenario& sc = job.scenario;
        try {
          World world(sc, sc.run.spectrum, sc.run.search);
          analysis::RunInfo info = make_run_info(sc, "sweep", sc.run.spectrum, sc.run.search);
          info.batch = batch;
          info.label = cells[job.cell].label;
          info.threads = jobs;
          analysis::RunWriter writer(std::move(info));
          for (const Override& o : cells[job.cell].assignment) writer.add_param(o.key, o.value);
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
            writer.abandon(store, analysis::RunStatus::kInterrupted, "interrupted by a signal");
            return;
          }
          writer.commit(store);
          std::lock_guard lock(mu);
          CellTotals& c = totals[job.cell];
          c.runs += t.runs;
          c.throughput += t.throughput;
          c.genie += t.genie;
          c.upload += t.upload;
          c.cycles += t.cycles;
          c.completed += t.completed;
          c.coverage += t.coverage;
          progress.update(++done, cells[job.cell].label);
        } catch (const std::exception& e) {
          std::lock_guard lock(mu);
          if (first_error.empty()) first_error = e.what();
          g_stop.store(true);
        }
      });
    }
    pool.join();
  }
  std::signal(SIGINT, old_int);
  if (!first_error.empty()) throw std::runtime_error(first_error);
  if (g_stop.load()) {
    progress.finish("interrupted");
    fmt::print(stderr, "interrupted: {} of {} runs committed to {}\n", done.load(), work.size(), db);
    return 130;
  }
  progress.finish();

  analysis::ResultTable t;
  t.columns = {"cell", "runs", "throughput_mbps", "genie_fraction", "upload_success",
               "cycles", "completed", "coverage"};
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const CellTotals& x = totals[c];
    const double n = x.runs > 0 ? x.runs : 1;
    t.rows.push_back({cells[c].label.empty() ? std::string("(all)") : cells[c].label,
                      static_cast<std::int64_t>(x.runs / std::max(1, work.front().scenario.run.episodes)),
                      x.throughput / n, x.genie / n, x.upload / n, x.cycles / n, x.completed / n,
                      x.coverage / n});
  }
  std::fputs(analysis::format_result(t, json ? analysis::OutputFormat::kJson
                                             : analysis::OutputFormat::kTable).c_str(), stdout);
  fmt::print(stderr, "results: {} runs of batch {} in {} (cosearch query {} sweep_summary)\n",
             work.size(), batch, db, db);
  return 0;
}

}  // namespace cosearch::scenarios
