// libFuzzer target for the scenario parser and the override parser. Input: scenario text,
// optionally followed by a NUL byte and override lines ("section.key=value", one per line).
// Bad input must end in cosearch::InputError and nothing else; good input must survive the
// round trip through resolved_text().
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "des/error.h"
#include "scenarios/config/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto nul = input.find('\0');
  const std::string_view text = input.substr(0, nul);
  std::vector<cosearch::scenarios::Override> overrides;
  try {
    if (nul != std::string_view::npos) {
      std::string_view rest = input.substr(nul + 1);
      while (!rest.empty() && overrides.size() < 16) {
        const auto nl = rest.find('\n');
        const std::string_view line = rest.substr(0, nl);
        if (!line.empty()) overrides.push_back(cosearch::scenarios::parse_override(line));
        if (nl == std::string_view::npos) break;
        rest.remove_prefix(nl + 1);
      }
    }
    const auto s = cosearch::scenarios::Scenario::parse(text, "fuzz.ini", overrides);
    const std::string resolved = s.resolved_text();
    const auto again = cosearch::scenarios::Scenario::parse(resolved, "resolved.ini");
    if (again.resolved_text() != resolved) std::abort();  // the round trip must be exact
  } catch (const cosearch::InputError&) {
    // Expected for bad input.
  }
  return 0;
}
