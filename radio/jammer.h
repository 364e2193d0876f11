#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "des/kernel.h"
#include "des/periodic.h"
#include "des/random.h"
#include "des/time.h"
#include "radio/config.h"

/// The jammers as event sources on their own clocks (MODEL §1, §2, §4): the paper's sweep, random
/// hopping and a reactive pattern.
namespace cosearch::radio {

/// Same-instant order of the spectrum events (lower runs first). A slot ending at t is rated
/// before a jammer hop at t, and the hop takes effect before the slot starting at t.
inline constexpr des::Priority kSlotEndPriority = 2;
inline constexpr des::Priority kJammerHopPriority = 4;
inline constexpr des::Priority kSlotStartPriority = 6;

/// Channel of a sweeping jammer after `hops` hops from `start`, moving `step` (+1 up, -1 down)
/// channels per hop and wrapping at `channels` (MODEL §1).
int sweep_channel(int start, int step, std::int64_t hops, int channels);
/// A random hop: uniform over the other channels-1 channels (the current one when channels = 1).
int random_hop_channel(int current, int channels, des::Rng& rng);
/// Probability that a random-hopping jammer is back on its channel after `hops` hops: the
/// k-step return probability of the chain that hops uniformly to one of the other M - 1
/// channels, p_k = 1/M + (M-1)/M (-1/(M-1))^k (p_0 = 1, p_1 = 0; 1 when channels = 1).
double random_return_probability(std::int64_t hops, int channels);
/// The channel `hops` (>= 0) random hops after `current`, drawn in one go from the exact k-step
/// distribution: `current` with random_return_probability(hops), else uniform over the other
/// channels. Consumes no draw for hops = 0 and one for hops = 1 (as random_hop_channel);
/// one uniform, plus one hop draw when it moves, for hops >= 2.
int random_channel_after(int current, int channels, std::int64_t hops, des::Rng& rng);

/// How often the UAVs used each channel over the last k slots (the reactive jammer's memory).
/// Fixed memory: k x uav_count channel entries, allocated at construction.
class ChannelUsage {
 public:
  ChannelUsage(int channels, std::size_t uav_count, int window_slots);
  /// Adds one slot's UAV channels (kNoChannel = -1 entries are ignored), dropping the oldest
  /// slot once k are held.
  void add_slot(std::span<const int> uav_channels);
  void clear();
  int count(int channel) const { return counts_[static_cast<std::size_t>(channel)]; }
  /// The rank-th most used channel (0 = most used; ties to the lower channel), or `fallback`
  /// when that channel was not used at all in the window.
  int most_used(int rank, int fallback) const;

 private:
  int channels_;
  std::size_t uav_count_;
  int window_;
  int filled_ = 0;
  int head_ = 0;
  std::vector<int> counts_;
  std::vector<int> ring_;  // window x uav_count
};

/// All jammers of a scenario: their channels, one des::PeriodicClock per jammer (period = dwell,
/// priority kJammerHopPriority) and the pattern logic. Jammer j hops at
/// epoch + offset + k dwell, k = 1, 2, ...; before its first hop it is on its start channel.
/// With dwell = one slot and offset 0 the sweep is the paper's: in slot s (from the epoch) a
/// jammer is on (start + s) mod M.
class JammerBank {
 public:
  /// Called just before jammer `jammer` changes channel at time `t` (the slot engine closes
  /// its current sub-interval there).
  using HopListener = void (*)(void* ctx, std::size_t jammer, des::Time t);

  /// Random hopping draws from stream "radio.jammer/<j>" of `seeds`; `uav_count` sizes the
  /// reactive memory. Registers one clock per jammer on `kernel` (once).
  JammerBank(des::Kernel& kernel, const RadioConfig& cfg, std::size_t uav_count,
             const des::SeedTree& seeds);
  JammerBank(const JammerBank&) = delete;
  JammerBank& operator=(const JammerBank&) = delete;
  ~JammerBank();

  /// (Re)starts every jammer's clock with time origin `epoch` and the given start channels
  /// (one per jammer, in [0, M)). Clears the reactive memory. If `epoch` is before now, the
  /// sweep resumes where it would be at now (hops before now are not replayed as events).
  void restart(des::Time epoch, std::span<const int> start_channels);
  /// Stops every clock (the jammers keep their channels).
  void stop();
  /// Stops the clocks but keeps each jammer's schedule: the hops until the next resume() are
  /// not run as events, resume() applies them in one step (fast-forward between windows).
  void suspend();
  /// Brings every suspended jammer to its state at `t` (>= its last hop; every hop at or
  /// before `t` applied, so call it where a hop at `t` would already have run) and restarts
  /// its clock at the next hop after `t`. Sweeps jump in closed form (sweep_channel); random
  /// hopping draws the k-step channel exactly (random_channel_after); a reactive jammer's
  /// memory does not change between slots, so any number of hops equals one. No-op for a
  /// running clock.
  void resume(des::Time t);
  bool suspended(std::size_t j) const { return suspended_[j] != 0; }
  void set_hop_listener(HopListener fn, void* ctx) {
    listener_ = fn;
    listener_ctx_ = ctx;
  }

  std::size_t count() const { return channel_.size(); }
  int channel(std::size_t j) const { return channel_[j]; }
  /// Every jammer's current channel.
  std::span<const int> channels() const { return channel_; }
  /// Time of jammer j's next hop.
  des::Time next_hop(std::size_t j) const { return next_hop_[j]; }

  /// Records one completed slot's UAV channels for the reactive pattern.
  void record_slot(std::span<const int> uav_channels) { usage_.add_slot(uav_channels); }
  const ChannelUsage& usage() const { return usage_; }

  /// Adds to share[m] the fraction of [t0, t1) that each jammer will spend on channel m
  /// (overlapping jammers add up, so a share may exceed 1). Exact for sweeps and reactive
  /// jammers; for random hopping exact for the first hop in the interval (the next channel is
  /// drawn one hop ahead), later hops inside the interval are assumed to stay.
  void predict_occupancy(des::Time t0, des::Time t1, std::span<double> share) const;

 private:
  struct Hopper {
    JammerBank* bank;
    std::size_t j;
    void on_tick(std::uint64_t tick) { bank->hop(j, tick); }
  };
  void hop(std::size_t j, std::uint64_t tick);
  int reactive_choice(std::size_t j) const;
  int channel_after_hop(std::size_t j, std::int64_t hop_index, int current) const;

  des::Kernel& kernel_;
  JammerPattern pattern_;
  int channels_;
  int step_;
  des::Time dwell_;
  des::Time offset_;
  des::Time epoch_{};
  std::vector<int> start_;
  std::vector<int> channel_;
  std::vector<int> next_random_;  // random pattern: the channel of the next hop, drawn ahead
  std::vector<des::Time> next_hop_;
  std::vector<std::int64_t> hops_;  // hop index of the current channel
  std::vector<char> suspended_;
  std::vector<des::Rng> rng_;
  std::vector<Hopper> hoppers_;
  std::vector<std::unique_ptr<des::PeriodicClock>> clocks_;
  ChannelUsage usage_;
  HopListener listener_ = nullptr;
  void* listener_ctx_ = nullptr;
};

}  // namespace cosearch::radio
