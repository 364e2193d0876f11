#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "learning/trainer.h"
#include "mission/policy.h"
#include "radio/channel_policy.h"
#include "scenarios/config/scenario.h"
#include "scenarios/tasks/tasks.h"

namespace cosearch::scenarios {

/// The one rule that tells a checkpoint from a policy name, for --spectrum, --search and the
/// keys run.spectrum and run.search alike: a value containing '/' or ending in ".ckpt" is a
/// checkpoint path; anything else is a policy name, never looked up as a file (so `--search
/// greedy` plays greedy even beside a file named `greedy`, and a mistyped checkpoint path is
/// an error, never a policy).
bool names_checkpoint(std::string_view value);
/// The rule in words, for error messages.
inline constexpr std::string_view kPolicyRule =
    "a value containing '/' or ending in .ckpt is a checkpoint path, anything else a policy name";

/// A trained spectrum checkpoint playing greedily as a channel policy: each UAV's actor sees
/// its RSSI of the previous slot, normalised as in SpectrumTask.
class LearnedChannelPolicy final : public radio::ChannelPolicy {
 public:
  /// Throws InputError when `path` is not a spectrum checkpoint for `uavs` x `channels`.
  LearnedChannelPolicy(const std::string& path, int uavs, int channels);
  void choose(const radio::SlotContext& ctx, std::span<int> out) override;
  std::string_view name() const override { return "learned"; }

 private:
  std::unique_ptr<learning::Policy> policy_;
  std::vector<float> obs_;
  std::vector<std::uint8_t> mask_;
};

/// A trained search checkpoint playing greedily as a search policy (observations as in
/// SearchTask, in the layout the checkpoint was trained on: its map's channel count tells
/// `learning.search_obs` and `learning.search_teammates`; the mask of MODEL §3 always applies).
class LearnedSearchPolicy final : public mission::SearchPolicy {
 public:
  /// Throws InputError when `path` is not a search checkpoint for `uavs` UAVs on `grid`.
  LearnedSearchPolicy(const std::string& path, int uavs, const mission::Grid& grid);
  void choose(const mission::SearchView& view, std::span<mission::Action> out) override;

 private:
  std::unique_ptr<learning::Policy> policy_;
  SearchObsLayout layout_{};
  std::vector<float> obs_;
  std::vector<std::uint8_t> mask_;
};

}  // namespace cosearch::scenarios
