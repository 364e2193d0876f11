#include "des/error.h"

#include <fmt/format.h>

namespace cosearch {
namespace {
std::string compose(const std::string& file, const std::string& key, const std::string& value,
                    const std::string& what) {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!key.empty()) out += fmt::format("{} = \"{}\": ", key, value);
  out += what;
  return out;
}
}  // namespace

InputError::InputError(std::string file, std::string key, std::string value, std::string what)
    : std::runtime_error(compose(file, key, value, what)),
      file_(std::move(file)),
      key_(std::move(key)),
      value_(std::move(value)),
      reason_(std::move(what)) {}

}  // namespace cosearch
