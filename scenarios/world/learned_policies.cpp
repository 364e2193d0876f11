#include "scenarios/world/learned_policies.h"

#include <fmt/format.h>

#include "des/error.h"
#include "learning/error.h"
#include "mission/tpm.h"
#include "scenarios/tasks/tasks.h"

namespace cosearch::scenarios {
namespace {

std::unique_ptr<learning::Policy> load_policy(const std::string& path, const std::string& key) {
  try {
    return learning::Policy::load(path);
  } catch (const learning::Error& e) {
    throw InputError(path, key, path, e.what());
  }
}

std::unique_ptr<learning::Policy> checked(std::unique_ptr<learning::Policy> p,
                                          const std::string& path, const std::string& key,
                                          int agents, int obs_dim, int actions) {
  const learning::TaskSpec& s = p->spec();
  if (s.num_agents != agents || s.obs_dim != obs_dim || s.num_actions != actions) {
    throw InputError(path, key, path,
                     fmt::format("checkpoint is for {} agents x {} inputs x {} actions, the "
                                 "scenario needs {} x {} x {}",
                                 s.num_agents, s.obs_dim, s.num_actions, agents, obs_dim, actions));
  }
  return p;
}

}  // namespace

bool names_checkpoint(std::string_view value) {
  return value.find('/') != std::string_view::npos || value.ends_with(".ckpt");
}

LearnedChannelPolicy::LearnedChannelPolicy(const std::string& path, int uavs, int channels)
    : policy_{checked(load_policy(path, "--spectrum"), path, "--spectrum", uavs, channels, channels)},
      obs_(static_cast<std::size_t>(channels)),
      mask_(static_cast<std::size_t>(channels), 1) {}

void LearnedChannelPolicy::choose(const radio::SlotContext& ctx, std::span<int> out) {
  for (int i = 0; i < ctx.uav_count; ++i) {
    const auto rssi = ctx.rssi(static_cast<std::size_t>(i));
    for (std::size_t m = 0; m < obs_.size(); ++m) obs_[m] = static_cast<float>((rssi[m] + 100.0) / 100.0);
    out[static_cast<std::size_t>(i)] = policy_->act(i, obs_, mask_);
  }
}

LearnedSearchPolicy::LearnedSearchPolicy(const std::string& path, int uavs, const mission::Grid& grid)
    : mask_(mission::kActionCount) {
  std::unique_ptr<learning::Policy> p = load_policy(path, "--search");
  // The layout the checkpoint was trained on, from its map's channel count.
  // Any other channel count (a spectrum checkpoint has none) fails the size check below.
  layout_ = SearchTask::layout_of(p->spec().obs_map.channels).value_or(SearchObsLayout{SearchObs::kMap, false});
  obs_.resize(static_cast<std::size_t>(SearchTask::observation_size(grid, layout_)));
  policy_ = checked(std::move(p), path, "--search", uavs, static_cast<int>(obs_.size()),
                    mission::kActionCount);
}

void LearnedSearchPolicy::choose(const mission::SearchView& view, std::span<mission::Action> out) {
  for (std::size_t i = 0; i < view.uavs.size(); ++i) {
    SearchTask::write_observation(view.grid, view.model, view.ltpm[i], view.uavs, static_cast<int>(i),
                                  layout_, obs_);
    for (int a = 0; a < mission::kActionCount; ++a) {
      mask_[static_cast<std::size_t>(a)] = view.masks[i].allows(static_cast<mission::Action>(a)) ? 1 : 0;
    }
    out[i] = static_cast<mission::Action>(policy_->act(static_cast<int>(i), obs_, mask_));
  }
}

}  // namespace cosearch::scenarios
