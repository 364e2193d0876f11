// `cosearch view`: a replay of stored runs in the browser (docs/VIEW.md).
#include <cstdio>
#include <iostream>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/rows.h"
#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/options.h"
#include "scenarios/view/episode.h"
#include "scenarios/view/view_server.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {

po::options_description view_server_options(view::ViewOptions& opt) {
  po::options_description d("view server");
  d.add_options()("bind", po::value(&opt.bind)->default_value(opt.bind), "address to listen on")(
      "allow-remote", po::bool_switch(&opt.allow_remote),
      "allow a non-loopback --bind (the view has no authentication)")(
      "idle-timeout", po::value(&opt.idle_timeout_s)->default_value(opt.idle_timeout_s),
      "close an HTTP connection (or a page not answering pings) silent this many seconds")(
      "max-connections", po::value(&opt.max_connections)->default_value(opt.max_connections),
      "connections at once; more are closed on accept");
  return d;
}

void check_view_port(int port, const char* key) {
  if (port < 0 || port > 65535) {
    throw InputError("", key, std::to_string(port), "must be in [0, 65535] (0: pick a free one)");
  }
}

view::RunMeta live_run_meta(const analysis::RunInfo& info, std::string kind, std::uint64_t seed) {
  view::RunMeta meta;
  meta.kind = std::move(kind);
  meta.status = "running";
  meta.trace_level = std::string(analysis::trace_level_name(info.trace_level));
  meta.spectrum = info.spectrum_policy;
  meta.search = info.search_policy;
  meta.episodes = info.episodes;
  meta.nx = info.grid_x.value_or(0);
  meta.ny = info.grid_y.value_or(0);
  meta.uavs = info.uavs.value_or(0);
  meta.channels = info.channels.value_or(0);
  meta.slots_per_cycle = info.slots_per_cycle.value_or(0);
  meta.cycle_limit = info.cycle_limit.value_or(0);
  view::fill_scene(meta, info.scenario_text, seed);
  return meta;
}

int cmd_view(const std::vector<std::string>& args) {
  view::ViewOptions opt;
  int port = opt.port;
  std::int64_t run = -1, episode = 0;
  po::options_description desc(
      "cosearch view RESULTS.db [options]\n\n"
      "Serves a replay of the runs in a results database to a browser: the map, the UAVs, the\n"
      "channels slot by slot and the curves (docs/VIEW.md). Read-only. Prints the URL when\n"
      "ready; SIGINT/SIGTERM stop it.\n\n"
      "options");
  desc.add_options()("help,h", "show this help")(
      "run", po::value(&run)->default_value(run), "run the page opens first (-1: the latest)")(
      "episode", po::value(&episode)->default_value(episode), "episode the page opens first")(
      "port", po::value(&port)->default_value(port), "TCP port (0: pick a free one)");
  desc.add(view_server_options(opt));
  ParsedCommand cmd = parse_command(args, desc, {"database"}, /*allow_overrides=*/false);
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (cmd.positional.size() != 1) {
    throw InputError("", "database", "", "cosearch view takes one results database");
  }
  check_view_port(port, "--port");
  if (episode < 0) throw InputError("", "--episode", std::to_string(episode), "must be >= 0");
  opt.port = static_cast<std::uint16_t>(port);
  view::ViewServer srv(opt, cmd.positional[0], nullptr);
  const std::string query =
      run >= 0 ? fmt::format("?run={}&episode={}", run, episode)
               : (episode > 0 ? fmt::format("?episode={}", episode) : std::string());
  fmt::print("listening on {}:{}\n", srv.address(), srv.port());
  fmt::print("open {}{}\n", srv.url(), query);
  std::fflush(stdout);
  srv.run(/*handle_signals=*/true);
  fmt::print(stderr, "cosearch view: stopped after {} connection(s)\n", srv.accepted_connections());
  return 0;
}

}  // namespace cosearch::scenarios
