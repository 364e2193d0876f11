#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <boost/program_options/options_description.hpp>

namespace cosearch::analysis {
struct RunInfo;
}
namespace cosearch::scenarios::view {
struct ViewOptions;
struct RunMeta;
}

namespace cosearch::scenarios {

/// One `cosearch` subcommand. `run` gets the arguments after the subcommand's name and
/// returns the exit status: 0 success, 1 failure of the job, 2 bad input.
struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

/// Every subcommand, in the order `cosearch --help` lists them.
const std::vector<Command>& commands();

int cmd_bench(const std::vector<std::string>& args);
int cmd_query(const std::vector<std::string>& args);
int cmd_run(const std::vector<std::string>& args);
int cmd_sweep(const std::vector<std::string>& args);
int cmd_train(const std::vector<std::string>& args);
int cmd_keys(const std::vector<std::string>& args);
int cmd_report(const std::vector<std::string>& args);
int cmd_serve(const std::vector<std::string>& args);
int cmd_study(const std::vector<std::string>& args);
int cmd_merge(const std::vector<std::string>& args);
int cmd_export(const std::vector<std::string>& args);
int cmd_view(const std::vector<std::string>& args);

/// The view server's options (--bind, --allow-remote, --idle-timeout, --max-connections),
/// shared by `view` and `run --view` (scenarios/cli/cmd_view.cpp).
boost::program_options::options_description view_server_options(view::ViewOptions& opt);
/// Throws InputError unless `port` is in [0, 65535]; `key` names the option.
void check_view_port(int port, const char* key);
/// What a live view shows of a run about to be played: its sizes, policies and scene, from
/// the run's RunInfo (`run --view`, `train --view`).
view::RunMeta live_run_meta(const analysis::RunInfo& info, std::string kind, std::uint64_t seed);

}  // namespace cosearch::scenarios
