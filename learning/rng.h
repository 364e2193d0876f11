#pragma once

#include <cstdint>
#include <string_view>

#include "core/random.h"

namespace cosearch::learning {

// The learner's random engine is the project's one (core/random.h: xoshiro256** with our own
// distributions), shared with des without linking it.
using core::Rng;
using core::splitmix64;

/// The seed of the learner's stream `name` of `seed` ("ppo.init", "ppo.act", "ppo.update",
/// "qmix.init", ...): core::stream_seed, the rule of des::SeedTree, so a new draw in one
/// part of the learner shifts no other part's numbers.
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::string_view name) {
  return core::stream_seed(seed, name);
}

}  // namespace cosearch::learning
