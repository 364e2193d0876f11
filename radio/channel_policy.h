#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "des/random.h"
#include "radio/assignment.h"

/// Channel policies: who transmits on which channel in a slot. One interface, implemented by
/// the non-learning references here and by the learned policies in scenarios.
namespace cosearch::radio {

/// A UAV that does not transmit in a slot (an idle slot, or a policy that stays silent).
inline constexpr int kNoChannel = -1;

/// The true state of one slot, shown only to policies whose wants_genie() is true (the oracle).
struct GenieView {
  /// Per channel: the share of this slot during which a jammer is on it (0 = free, 1 = jammed
  /// all slot; overlapping jammers add, so values may exceed 1).
  std::span<const double> jammed_share;
  std::span<const double> free_rate_bps;  ///< per UAV: interference-free rate B log2(1 + S/N)
  std::span<const double> signal_w;       ///< per UAV: P_u G_i received at the GCS (W)
  double noise_w = 0.0;                   ///< B sigma^2 (W)
  double bandwidth_hz = 0.0;
};

/// What a policy knows when it picks the channels of slot `slot`.
struct SlotContext {
  std::uint64_t slot = 0;  ///< the engine's slot counter
  int uav_count = 0;
  int channel_count = 0;
  /// Per UAV: its channel in the previous slot (kNoChannel after an idle slot or at start).
  std::span<const int> previous_channels;
  /// uav_count x channel_count, row-major: row i is the RSSI (dBm) UAV i observed in the
  /// previous slot (MODEL §4, paper Eq. 38). All noise_dbm before any slot ran.
  std::span<const double> rssi_dbm;
  double noise_dbm = -100.0;         ///< the noise floor of the RSSI
  const GenieView* genie = nullptr;  ///< non-null only for policies with wants_genie()

  std::span<const double> rssi(std::size_t uav) const {
    return rssi_dbm.subspan(uav * static_cast<std::size_t>(channel_count),
                            static_cast<std::size_t>(channel_count));
  }
};

/// Picks every UAV's channel for one slot. Called once per slot from the SlotStart handler;
/// must not allocate. `channels_out` has uav_count entries, each in [0, M) or kNoChannel.
class ChannelPolicy {
 public:
  virtual ~ChannelPolicy() = default;
  virtual void choose(const SlotContext& ctx, std::span<int> channels_out) = 0;
  /// True for the oracle: the engine then fills SlotContext::genie (costs a prediction).
  virtual bool wants_genie() const { return false; }
  /// Forgets any history (a new episode).
  virtual void reset() {}
  virtual std::string_view name() const = 0;
};

/// Sizes and streams for make_channel_policy.
struct PolicyOptions {
  int uav_count = 3;
  int channel_count = 16;
  des::Rng rng{};                  ///< for random / sense-avoid draws (the caller names the stream)
  double jam_threshold_db = 10.0;  ///< a channel counts as jammed when RSSI > noise + this
};

/// Builds a policy by name: "genie", "random", "fixed", "round-robin", "sense-avoid",
/// "sense-avoid-sticky", "sweep-predict". Unknown names throw cosearch::InputError (key
/// "policy").
std::unique_ptr<ChannelPolicy> make_channel_policy(std::string_view name, const PolicyOptions& opt);
/// The names make_channel_policy accepts.
std::span<const std::string_view> channel_policy_names();

/// Each UAV picks a channel uniformly at random every slot.
class RandomPolicy final : public ChannelPolicy {
 public:
  explicit RandomPolicy(des::Rng rng) : rng_{rng} {}
  void choose(const SlotContext& ctx, std::span<int> out) override;
  std::string_view name() const override { return "random"; }

 private:
  des::Rng rng_;
};

/// UAV i stays on channel floor(i M / N) (distinct while N <= M).
class FixedPolicy final : public ChannelPolicy {
 public:
  void choose(const SlotContext& ctx, std::span<int> out) override;
  std::string_view name() const override { return "fixed"; }
};

/// UAV i hops to (floor(i M / N) + slot) mod M: distinct channels moving up one per slot.
class RoundRobinPolicy final : public ChannelPolicy {
 public:
  void choose(const SlotContext& ctx, std::span<int> out) override;
  std::string_view name() const override { return "round-robin"; }
};

/// Sense and avoid (MODEL §5 baseline): every slot each UAV draws uniformly among the channels
/// its own RSSI showed clear (<= noise + threshold) in the last slot; with `sticky` it keeps
/// its channel while that stays clear. MODEL §4's reference fraction 0.70 is the non-sticky one.
class SenseAvoidPolicy final : public ChannelPolicy {
 public:
  SenseAvoidPolicy(des::Rng rng, int channel_count, double threshold_db, bool sticky);
  void choose(const SlotContext& ctx, std::span<int> out) override;
  std::string_view name() const override { return sticky_ ? "sense-avoid-sticky" : "sense-avoid"; }

 private:
  des::Rng rng_;
  double threshold_db_;
  bool sticky_;
  std::vector<int> clear_;
};

/// Predicts the jammers' sweep from the RSSI history and keeps the UAVs off the channels the
/// jammers will occupy, on distinct channels (a coordinated heuristic).
///
/// Each slot it marks a channel hot when every UAV saw it above noise + threshold (the minimum
/// over the UAVs' rows removes each UAV's own transmission from the GCS-side RSSI). Every
/// channel that turned hot is explained by the nearest channel hot the slot before; that
/// displacement d (|d| <= 4) is how far a jammer moved in one slot: always +1 for the paper's
/// sweep, a mix of 0 and +-1 for an unknown longer dwell or a phase offset, +-2..3 for dwells
/// under a slot; a hot set that only stayed or shrank counts as d = 0. The shifts seen in the
/// last 16 slots are plausible; the risky set of the next slot is the hot set moved by each
/// plausible shift (without history: the hot set and both neighbours). If that leaves fewer
/// channels than UAVs, only the shift that best maps the previous hot set onto the current one
/// is used (a fast sweep moves its whole block), then only the hot set. Jammers sharing a
/// channel only shrink the hot set. A UAV keeps its channel while it is not risky; otherwise it
/// moves to the free non-risky channel that the sweep reaches last.
class SweepPredictPolicy final : public ChannelPolicy {
 public:
  SweepPredictPolicy(int uav_count, int channel_count, double threshold_db);
  void choose(const SlotContext& ctx, std::span<int> out) override;
  void reset() override;
  std::string_view name() const override { return "sweep-predict"; }

 private:
  static constexpr int kMemory = 16;   // slots a seen shift stays plausible
  static constexpr int kMaxShift = 4;  // channels a sweep may move per slot (dwell >= 1/4 slot)
  static constexpr int kAllShifts = 1 << 20;
  void record_shifts();
  int best_overlap_shift() const;
  /// risky := hot moved by `only_shift`, or by every recently seen shift (kAllShifts).
  void predict(int only_shift);

  int m_;
  double threshold_db_;
  bool have_prev_ = false;
  int slots_seen_ = 0;
  std::vector<char> hot_, prev_hot_, risky_, taken_;
  std::vector<int> shift_seen_;  // per shift + M: last slot index (slots_seen_) it was best
};

/// The oracle (MODEL §4, "Genie reference"): from the true jammer state of the slot, the exact
/// max-weight assignment of UAVs to distinct channels, weight = interference-free rate x the
/// unjammed share of the slot (Hungarian algorithm, general N and M). Ties prefer the previous
/// channel (a 1e-9 relative bonus). When fewer unjammed channels than UAVs remain, a UAV left
/// on a jammed channel moves to share the free channel that raises the true sum rate most
/// (collision rates from the signal powers), if any does. With N > M the best M UAVs get
/// distinct channels and the rest share likewise.
class GeniePolicy final : public ChannelPolicy {
 public:
  GeniePolicy(int uav_count, int channel_count);
  void choose(const SlotContext& ctx, std::span<int> out) override;
  bool wants_genie() const override { return true; }
  std::string_view name() const override { return "genie"; }

 private:
  double channel_sum_rate(const SlotContext& ctx, std::span<const int> channels, int channel,
                          int extra_uav) const;
  AssignmentSolver solver_;
  std::vector<double> weight_;
  std::vector<int> pick_;
};

/// Plays channels set from outside (the RL adapter: set_channels(actions) before each slot).
class ExternalPolicy final : public ChannelPolicy {
 public:
  explicit ExternalPolicy(int uav_count)
      : channels_(static_cast<std::size_t>(uav_count), kNoChannel) {}
  void set_channels(std::span<const int> channels);
  void choose(const SlotContext& ctx, std::span<int> out) override;
  std::string_view name() const override { return "external"; }

 private:
  std::vector<int> channels_;
};

}  // namespace cosearch::radio
