// The `cosearch` command line: a thin dispatcher over the subcommands in scenarios/cli/cli.h.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <boost/program_options/errors.hpp>
#include <fmt/format.h>

#include "des/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/world/world.h"

namespace {

void print_usage() {
  fmt::print("usage: cosearch COMMAND [options]\n\n"
             "Discrete-event co-simulator for multi-UAV collaborative search under jamming.\n\n"
             "commands:\n");
  for (const auto& c : cosearch::scenarios::commands()) fmt::print("  {:<8} {}\n", c.name, c.summary);
  fmt::print("\n`cosearch COMMAND --help` for a command's options; `cosearch --version`.\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_usage();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    fmt::print("cosearch {} ({})\n", COSEARCH_VERSION, cosearch::scenarios::git_revision());
    return 0;
  }
  const std::string name = args[0];
  args.erase(args.begin());
  for (const auto& c : cosearch::scenarios::commands()) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const cosearch::InputError& e) {
      fmt::print(stderr, "error: {}\n", e.what());
      return 2;
    } catch (const boost::program_options::error& e) {
      fmt::print(stderr, "error: cosearch {}: {}\n", name, e.what());
      return 2;
    } catch (const std::exception& e) {
      fmt::print(stderr, "error: cosearch {}: {}\n", name, e.what());
      return 1;
    }
  }
  fmt::print(stderr, "error: unknown command '{}' (see cosearch --help)\n", name);
  return 2;
}
