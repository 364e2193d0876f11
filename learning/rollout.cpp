#include "learning/rollout.h"

namespace cosearch::learning {

void Rollout::resize(int num_steps, int num_envs, const TaskSpec& task) {
  steps = num_steps;
  envs = num_envs;
  spec = task;
  const std::size_t te = static_cast<std::size_t>(num_steps) * num_envs;
  const std::size_t tei = te * task.num_agents;
  obs.assign(tei * task.obs_dim, 0.0f);
  state.assign(te * task.state_dim, 0.0f);
  mask.assign(tei * task.num_actions, 0);
  action.assign(tei, 0);
  label.assign(tei, -1);
  log_prob.assign(tei, 0.0f);
  value.assign(tei, 0.0f);
  reward.assign(tei, 0.0f);
  next_value.assign(tei, 0.0f);
  terminated.assign(te, 0);
  truncated.assign(te, 0);
  const std::size_t ei = static_cast<std::size_t>(num_envs) * task.num_agents;
  last_obs.assign(ei * task.obs_dim, 0.0f);
  last_state.assign(static_cast<std::size_t>(num_envs) * task.state_dim, 0.0f);
  last_mask.assign(ei * task.num_actions, 0);
}

}  // namespace cosearch::learning
