#pragma once

#include <cstdint>
#include <string_view>

#include "core/random.h"

namespace cosearch::des {

using core::fnv1a64;
using core::Rng;
using core::splitmix64;

/// Derives independent, reproducible random streams from one scenario seed and a stream
/// name ("radio.fading", "radio.jammer/2", "mission.sensor/uav=1"). Named streams mean a
/// new module shifts no other module's numbers.
class SeedTree {
 public:
  explicit SeedTree(std::uint64_t seed) : seed_{seed} {}

  std::uint64_t seed() const { return seed_; }
  /// The 64-bit seed of stream `name` (core::stream_seed).
  std::uint64_t derive(std::string_view name) const { return core::stream_seed(seed_, name); }
  /// An engine for stream `name`.
  Rng stream(std::string_view name) const { return Rng{derive(name)}; }
  /// An engine for stream "name/index" (per agent, per jammer, per episode).
  Rng stream(std::string_view name, std::uint64_t index) const;
  /// A child tree for a sub-scope (for example one episode): its streams differ from ours.
  SeedTree child(std::string_view name, std::uint64_t index) const;

 private:
  std::uint64_t seed_;
};

/// The seeds of episode `k` of a run seeded `seed`: SeedTree(core::episode_seed(seed, k)),
/// which is SeedTree(seed).child("episode", k). The one rule by which `cosearch run`,
/// `cosearch train` and `cosearch serve` draw episode k.
inline SeedTree episode_seeds(std::uint64_t seed, std::uint64_t k) {
  return SeedTree(core::episode_seed(seed, k));
}

}  // namespace cosearch::des
