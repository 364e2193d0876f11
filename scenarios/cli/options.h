#pragma once

#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "scenarios/config/scenario.h"

namespace cosearch::scenarios {

/// A subcommand's arguments parsed with Boost.Program_options: the known options in `vm`, the
/// positional arguments in order, and every `--section.key=value` as a scenario override.
/// An unknown option that is not a dotted scenario key throws InputError.
struct ParsedCommand {
  boost::program_options::variables_map vm;
  std::vector<std::string> positional;
  std::vector<Override> overrides;
};

/// `positional_names` name the positional arguments for messages (the last may repeat).
ParsedCommand parse_command(const std::vector<std::string>& args,
                            const boost::program_options::options_description& desc,
                            const std::vector<std::string>& positional_names,
                            bool allow_overrides = true);

}  // namespace cosearch::scenarios
