#include "des/random.h"

#include <fmt/format.h>

namespace cosearch::des {

Rng SeedTree::stream(std::string_view name, std::uint64_t index) const {
  return Rng{derive(fmt::format("{}/{}", name, index))};
}

SeedTree SeedTree::child(std::string_view name, std::uint64_t index) const {
  return SeedTree{derive(fmt::format("{}/{}", name, index))};
}

}  // namespace cosearch::des
