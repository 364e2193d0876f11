// `cosearch run`: episodes of the co-simulation for one scenario, stored as one run in the
// results database, with a summary table on stdout.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/query.h"
#include "analysis/run_writer.h"
#include "analysis/store.h"
#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/interrupt.h"
#include "scenarios/cli/options.h"
#include "scenarios/cli/progress.h"
#include "scenarios/config/scenario.h"
#include "scenarios/world/world.h"
#include "scenarios/view/live_feed.h"
#include "scenarios/view/view_server.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {
namespace {

// The per-episode rows and their mean; with `bounds`, each episode's exact team-tour bound and
// its cycles over that bound (MODEL §6) as two more columns.
analysis::ResultTable summary_table(const std::vector<EpisodeStats>& eps, bool perfect,
                                    bool bounds) {
  analysis::ResultTable t;
  t.columns = {"episode", "cycles", "completed", "coverage", "found", "wrongly_cleared",
               "throughput_mbps", "genie_fraction", "upload_success"};
  if (bounds) {
    t.columns.emplace_back("tour_bound");
    t.columns.emplace_back("cycles_over_tour");
  }
  auto add = [&](analysis::Value label, const EpisodeStats& e, double cycles, double completed) {
    std::vector<analysis::Value> row;
    row.emplace_back(std::move(label));
    row.emplace_back(cycles);
    row.emplace_back(completed);
    row.emplace_back(e.search.final_coverage);
    row.emplace_back(double(e.search.targets_found));
    row.emplace_back(double(e.search.targets_wrongly_cleared));
    if (perfect) {
      row.emplace_back(std::monostate{});
      row.emplace_back(std::monostate{});
    } else {
      row.emplace_back(e.mean_sum_rate_bps() / 1e6);
      row.emplace_back(e.genie_fraction());
    }
    row.emplace_back(e.upload_success());
    t.rows.push_back(std::move(row));
  };
  auto ratio_or_null = [](double num, double den) -> analysis::Value {
    if (den > 0) return num / den;
    return std::monostate{};
  };
  EpisodeStats mean;
  double cycles = 0, completed = 0, found = 0, wrong = 0, cov = 0;
  double tours = 0, tour_cycles = 0;  // over the episodes with a tour bound
  int toured = 0;
  for (std::size_t k = 0; k < eps.size(); ++k) {
    const EpisodeStats& e = eps[k];
    add(static_cast<std::int64_t>(k), e, double(e.search.cycles),
        e.search.cycles_to_completion ? 1.0 : 0.0);
    if (bounds) {
      const bool has = e.bounds && e.bounds->tour;
      const double tour = has ? double(*e.bounds->tour) : 0.0;
      t.rows.back().push_back(has ? analysis::Value(tour) : analysis::Value(std::monostate{}));
      t.rows.back().push_back(ratio_or_null(double(e.search.cycles), tour));
      if (has) {
        tours += tour;
        tour_cycles += double(e.search.cycles);
        ++toured;
      }
    }
    cycles += double(e.search.cycles);
    completed += e.search.cycles_to_completion ? 1.0 : 0.0;
    found += e.search.targets_found;
    wrong += e.search.targets_wrongly_cleared;
    cov += e.search.final_coverage;
    mean.slots += e.slots;
    mean.sum_rate_bps_total += e.sum_rate_bps_total;
    mean.genie_rate_bps_total += e.genie_rate_bps_total;
    mean.uav_cycles += e.uav_cycles;
    mean.uploads_ok += e.uploads_ok;
  }
  if (eps.size() > 1) {
    const double n = double(eps.size());
    mean.search.final_coverage = cov / n;
    std::vector<analysis::Value> row;
    add(std::string("mean"), mean, cycles / n, completed / n);
    t.rows.back()[4] = found / n;
    t.rows.back()[5] = wrong / n;
    if (bounds) {
      // The mean bound, and the ratio of the means (total cycles / total bound) over the
      // episodes that have one.
      t.rows.back().push_back(toured > 0 ? analysis::Value(tours / toured)
                                         : analysis::Value(std::monostate{}));
      t.rows.back().push_back(ratio_or_null(tour_cycles, tours));
    }
  }
  return t;
}

}  // namespace

int cmd_run(const std::vector<std::string>& args) {
  std::string scenario_path, spectrum, search, db = "results.db", trace;
  int episodes = 0;
  std::uint64_t seed = 0;
  bool json = false, quiet = false, view_wait = false, bounds = false;
  int view_port = -1, view_pace_ms = 0;
  view::ViewOptions view_opt;
  po::options_description desc(
      "cosearch run [SCENARIO] [options] [--section.key=value ...]\n\n"
      "Runs episodes of the co-simulation and stores them as one run (one transaction).\n"
      "SCENARIO defaults to the built-in model defaults (docs/MODEL.md) (= scenarios/paper.ini).\n"
      "Any scenario key can be overridden: --jammer.count=5 --radio.rssi_model=uav\n\n"
      "options");
  desc.add_options()("help,h", "show this help")(
      "spectrum", po::value(&spectrum),
      "channel policy: "
      "perfect|genie|random|fixed|round-robin|sense-avoid|sense-avoid-sticky|sweep-predict "
      "(default: run.spectrum)")(
      "search", po::value(&search),
      "search policy: lawnmower|spiral|greedy|tour|rollout|oracle-tour or a checkpoint file "
      "(default: run.search)")("episodes", po::value(&episodes),
                               "episodes (default: run.episodes)")(
      "seed", po::value(&seed), "scenario seed (default: run.seed)")(
      "trace", po::value(&trace), "summary|cycles|full (default: run.trace)")(
      "db", po::value(&db)->default_value(db), "results database (SQLite)")(
      "json", po::bool_switch(&json), "one JSON object per summary row on stdout")(
      "bounds", po::bool_switch(&bounds),
      "also compute each episode's lower bounds on its cycles (docs/MODEL.md §6) into the "
      "episode_bounds table, and print the exact team-tour bound beside the cycles")(
      "quiet,q", po::bool_switch(&quiet), "no progress on stderr")(
      "view", po::value(&view_port),
      "serve the run as it happens to a browser on this port (0: pick one; docs/VIEW.md); "
      "after the run, keep serving until SIGINT/SIGTERM")(
      "view-wait", po::bool_switch(&view_wait), "with --view: start only once a page is open")(
      "view-pace", po::value(&view_pace_ms)->default_value(0),
      "with --view: wait this many ms of wall time after each cycle (the results do not change)");
  desc.add(view_server_options(view_opt));
  ParsedCommand cmd = parse_command(args, desc, {"scenario"});
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (!cmd.positional.empty()) scenario_path = cmd.positional[0];
  std::vector<Override> overrides = cmd.overrides;
  if (cmd.vm.count("episodes")) overrides.push_back({"run.episodes", std::to_string(episodes)});
  if (cmd.vm.count("seed")) overrides.push_back({"run.seed", std::to_string(seed)});
  if (cmd.vm.count("trace")) overrides.push_back({"run.trace", trace});
  if (cmd.vm.count("spectrum")) overrides.push_back({"run.spectrum", spectrum});
  if (cmd.vm.count("search")) overrides.push_back({"run.search", search});
  const Scenario sc = scenario_path.empty() ? Scenario::defaults(overrides)
                                            : Scenario::load(scenario_path, overrides);

  // Everything that can fail on input fails before the database is touched.
  World world(sc, sc.run.spectrum, sc.run.search);
  world.set_bounds(bounds);
  analysis::Store store(db);
  analysis::RunWriter writer(make_run_info(sc, "run", sc.run.spectrum, sc.run.search));

  // --view: a live feed on the writer's rows and a server on its own thread.
  std::unique_ptr<view::LiveFeed> feed;
  std::unique_ptr<view::ViewServer> viewer;
  if (cmd.vm.count("view")) {
    check_view_port(view_port, "--view");
    if (view_pace_ms < 0 || view_pace_ms > 60000) {
      throw InputError("", "--view-pace", std::to_string(view_pace_ms), "must be in [0, 60000] ms");
    }
    view_opt.port = static_cast<std::uint16_t>(view_port);
    feed = std::make_unique<view::LiveFeed>(live_run_meta(writer.info(), "run", sc.run.seed));
    feed->set_pace(std::chrono::milliseconds(view_pace_ms));
    viewer = std::make_unique<view::ViewServer>(view_opt, "", feed.get());
    feed->set_notify([v = viewer.get()] { v->wake_live(); });
    writer.set_observer(feed.get());
    viewer->start_background();
    fmt::print(stderr, "view: live at {}\n", viewer->url());
  }

  std::vector<EpisodeStats> eps;
  std::int64_t run_id = -1;
  {
    const InterruptGuard interrupt;
    if (viewer && view_wait) {
      fmt::print(stderr, "view: waiting for a page to open {}\n", viewer->url());
      while (viewer->websocket_sessions() == 0 && !interrupt.requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    try {
      Progress progress("run", static_cast<std::uint64_t>(sc.run.episodes), "episodes");
      progress.set_enabled(!quiet);
      for (int e = 0; e < sc.run.episodes; ++e) {
        EpisodeStats st;
        if (!world.run_episode(e, &writer, st, &interrupt.flag())) break;
        eps.push_back(st);
        progress.update(
            static_cast<std::uint64_t>(e) + 1,
            fmt::format("coverage {:.3f}, cycles {}", st.search.final_coverage, st.search.cycles));
        if (interrupt.requested()) break;
      }
      if (interrupt.requested()) {
        progress.finish("interrupted");
        run_id =
            writer.abandon(store, analysis::RunStatus::kInterrupted, "interrupted by a signal");
        fmt::print(stderr, "interrupted: run {} recorded as interrupted in {}, no rows kept\n",
                   run_id, db);
        return kInterruptedExitCode;
      }
      progress.finish();
      writer.add_param("fingerprint", fmt::format("{:016x}", world.fingerprint()));
      writer.add_param("events", std::to_string(world.kernel().events_processed()));
      run_id = writer.commit(store);
      if (feed) feed->finish(run_id);
    } catch (const std::exception& e) {
      try {
        writer.abandon(store, analysis::RunStatus::kFailed, e.what());
      } catch (...) {
      }
      throw;
    }
  }

  const analysis::ResultTable table = summary_table(eps, world.perfect_spectrum(), bounds);
  if (json) {
    std::fputs(analysis::format_result(table, analysis::OutputFormat::kJson).c_str(), stdout);
  } else {
    fmt::print("scenario {} | spectrum {} | search {} | seed {} | {} episode(s)\n",
               sc.path.empty() ? "(defaults)" : sc.path, sc.run.spectrum, sc.run.search,
               sc.run.seed, eps.size());
    std::fputs(analysis::format_result(table, analysis::OutputFormat::kTable).c_str(), stdout);
  }
  fmt::print(stderr, "results: run {} in {} (sqlite3 {} \"select * from throughput where run_id = {}\")\n",
             run_id, db, db, run_id);
  if (viewer) {
    // The run is stored; the page may still replay it from the live feed.
    fmt::print(stderr, "view: run {} done; still serving {} (Ctrl-C to stop)\n", run_id,
               viewer->url());
    {
      const InterruptGuard interrupt;
      while (!interrupt.requested()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    writer.set_observer(nullptr);
    viewer->stop();
  }
  return 0;
}

}  // namespace cosearch::scenarios
