#include "scenarios/learned_policies.h"

#include <fmt/format.h>

#include "des/error.h"
#include "learning/error.h"
#include "mission/tpm.h"

namespace cosearch::scenarios {
namespace {

std::unique_ptr<learning::Policy> load_checked(const std::string& path, const std::string& key,
                                               int agents, int obs_dim, int actions) {
  std::unique_ptr<learning::Policy> p;
  try {
    p = learning::Policy::load(path);
  } catch (const learning::Error& e) {
    throw InputError(path, key, path, e.what());
  }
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

LearnedChannelPolicy::LearnedChannelPolicy(const std::string& path, int uavs, int channels)
    : policy_{load_checked(path, "--spectrum", uavs, channels, channels)},
      obs_(static_cast<std::size_t>(channels)),
      mask_(static_cast<std::size_t>(channels), 1) {}

void LearnedChannelPolicy::choose(const radio::SlotContext& ctx, std::span<int> out) {
  for (int i = 0; i < ctx.uav_count; ++i) {
    const auto rssi = ctx.rssi(static_cast<std::size_t>(i));
    for (std::size_t m = 0; m < obs_.size(); ++m) obs_[m] = static_cast<float>((rssi[m] + 100.0) / 100.0);
    out[static_cast<std::size_t>(i)] = policy_->act(i, obs_, mask_);
  }
}

LearnedSearchPolicy::LearnedSearchPolicy(const std::string& path, int uavs, int obs_dim)
    : policy_{load_checked(path, "--search", uavs, obs_dim, mission::kActionCount)},
      obs_(static_cast<std::size_t>(obs_dim)),
      mask_(mission::kActionCount) {}

void LearnedSearchPolicy::choose(const mission::SearchView& view, std::span<mission::Action> out) {
  for (std::size_t i = 0; i < view.uavs.size(); ++i) {
    // As SearchTask::write_observation: LTPM as p, the cell normalised, last heading one-hot.
    const mission::Tpm& ltpm = view.ltpm[i];
    const std::size_t cells = ltpm.q.size();
    for (std::size_t k = 0; k < cells; ++k) {
      obs_[k] = static_cast<float>(mission::probability_from_log_odds(ltpm.q[k]));
    }
    const mission::UavState& u = view.uavs[i];
    obs_[cells] = static_cast<float>(u.cell.x) / static_cast<float>(view.grid.nx);
    obs_[cells + 1] = static_cast<float>(u.cell.y) / static_cast<float>(view.grid.ny);
    for (int d = 0; d < mission::kHeadingCount; ++d) {
      obs_[cells + 2 + static_cast<std::size_t>(d)] = d == u.last_heading ? 1.0f : 0.0f;
    }
    for (int a = 0; a < mission::kActionCount; ++a) {
      mask_[static_cast<std::size_t>(a)] = view.masks[i].allows(static_cast<mission::Action>(a)) ? 1 : 0;
    }
    out[i] = static_cast<mission::Action>(policy_->act(static_cast<int>(i), obs_, mask_));
  }
}

}  // namespace cosearch::scenarios
