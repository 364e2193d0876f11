// `cosearch serve`: the learning tasks over TCP for external agents (PROTOCOL.md).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/options.h"
#include "scenarios/config/scenario.h"
#include "scenarios/server/server.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {

int cmd_serve(const std::vector<std::string>& args) {
  server::ServerOptions opt;
  server::ServeConfig cfg;
  int port = opt.port;
  std::size_t max_message = cfg.max_message;
  po::options_description desc(
      "cosearch serve [SCENARIO] [options] [--section.key=value ...]\n\n"
      "Serves the spectrum and search learning tasks over TCP (protocol: PROTOCOL.md).\n"
      "Each connection gets its own environment. SCENARIO (default: the SPEC defaults) and the\n"
      "overrides are the base of every reset; a reset may add its own overrides.\n"
      "Prints 'listening on ADDRESS:PORT' when ready. SIGINT/SIGTERM stop it.\n\n"
      "options");
  desc.add_options()("help,h", "show this help")(
      "bind", po::value(&opt.bind)->default_value(opt.bind), "address to listen on")(
      "port", po::value(&port)->default_value(port), "TCP port (0: pick a free one)")(
      "threads", po::value(&opt.threads)->default_value(opt.threads), "threads serving sessions")(
      "idle-timeout", po::value(&opt.idle_timeout_s)->default_value(opt.idle_timeout_s),
      "close a connection silent for this many seconds")(
      "max-message", po::value(&max_message)->default_value(max_message),
      "largest request payload in bytes (larger: error reply, then close)")(
      "spectrum-slots", po::value(&cfg.spectrum_slots)->default_value(cfg.spectrum_slots),
      "slots per spectrum episode (a reset's \"slots\" overrides it)")(
      "allow-remote", po::bool_switch(&opt.allow_remote),
      "allow a non-loopback --bind (the protocol has no authentication)");
  ParsedCommand cmd = parse_command(args, desc, {"scenario"});
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (port < 0 || port > 65535) {
    throw InputError("", "--port", std::to_string(port), "must be in [0, 65535]");
  }
  if (cfg.spectrum_slots < 1) {
    throw InputError("", "--spectrum-slots", std::to_string(cfg.spectrum_slots), "must be >= 1");
  }
  opt.port = static_cast<std::uint16_t>(port);
  cfg.max_message = max_message;
  cfg.overrides = cmd.overrides;
  if (!cmd.positional.empty()) {
    const std::string& path = cmd.positional[0];
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", "", "cannot read the scenario file");
    std::ostringstream text;
    text << in.rdbuf();
    cfg.scenario_text = text.str();
    cfg.scenario_name = path;
    if (cfg.scenario_text.empty()) cfg.scenario_text = "\n";  // an empty file = defaults
  }
  // Fail on a bad scenario now, not at the first client's reset.
  if (cfg.scenario_text.empty()) {
    (void)Scenario::defaults(cfg.overrides);
  } else {
    (void)Scenario::parse(cfg.scenario_text, cfg.scenario_name, cfg.overrides);
  }
  server::Server srv(opt, cfg);
  fmt::print("listening on {}:{}\n", srv.address(), srv.port());
  std::fflush(stdout);
  srv.run(/*handle_signals=*/true);
  fmt::print(stderr, "cosearch serve: stopped after {} connection(s)\n", srv.accepted_connections());
  return 0;
}

}  // namespace cosearch::scenarios
