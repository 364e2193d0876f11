#include "scenarios/cli/options.h"

#include <fmt/format.h>

#include "des/error.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {

ParsedCommand parse_command(const std::vector<std::string>& args,
                            const po::options_description& desc,
                            const std::vector<std::string>& positional_names,
                            bool allow_overrides) {
  ParsedCommand out;
  po::options_description all;
  all.add(desc);
  all.add_options()("__positional", po::value<std::vector<std::string>>());
  po::positional_options_description pos;
  pos.add("__positional", -1);
  const po::parsed_options parsed =
      po::command_line_parser(args).options(all).positional(pos).allow_unregistered().run();
  for (const po::option& o : parsed.options) {
    if (!o.unregistered) continue;
    const std::string token = o.original_tokens.empty() ? o.string_key : o.original_tokens[0];
    if (allow_overrides && token.rfind("--", 0) == 0 && o.string_key.find('.') != std::string::npos) {
      // "--jammer.count=5" or "--jammer.count 5"
      std::string value;
      if (!o.value.empty()) value = o.value[0];
      if (token.find('=') == std::string::npos && o.original_tokens.size() > 1) {
        value = o.original_tokens[1];
      }
      if (token.find('=') == std::string::npos && o.value.empty() && o.original_tokens.size() < 2) {
        throw InputError("", o.string_key, "", "a scenario override needs a value: --section.key=value");
      }
      out.overrides.push_back(Override{o.string_key, value});
    } else {
      throw InputError("", token, "", "unknown option (see --help)");
    }
  }
  po::store(parsed, out.vm);
  po::notify(out.vm);
  if (out.vm.count("__positional")) {
    out.positional = out.vm["__positional"].as<std::vector<std::string>>();
  }
  const bool repeats = !positional_names.empty() && positional_names.back().ends_with("...");
  if (!repeats && out.positional.size() > positional_names.size()) {
    throw InputError("", out.positional[positional_names.size()], "",
                     "unexpected argument (see --help)");
  }
  return out;
}

}  // namespace cosearch::scenarios
