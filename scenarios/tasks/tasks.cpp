#include "scenarios/tasks/tasks.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <string_view>
#include <utility>

#include "des/random.h"

namespace cosearch::scenarios {
namespace {

// Writes the metrics into `out` in place, so a caller that keeps its vector (the server asks
// after every step) reuses the names' storage and allocates nothing after the first call.
void assign_metrics(std::vector<learning::Metric>& out,
                    std::initializer_list<std::pair<std::string_view, double>> metrics) {
  out.resize(metrics.size());
  std::size_t i = 0;
  for (const auto& [name, value] : metrics) {
    out[i].name.assign(name);
    out[i].value = value;
    ++i;
  }
}

}  // namespace

void ExternalChannelPolicy::choose(const radio::SlotContext& ctx, std::span<int> out) {
  for (int i = 0; i < ctx.uav_count; ++i) {
    out[static_cast<std::size_t>(i)] =
        static_cast<std::size_t>(i) < channels_.size() ? channels_[static_cast<std::size_t>(i)]
                                                       : radio::kNoChannel;
  }
}

// ---- SpectrumTask ---------------------------------------------------------------------------

SpectrumTask::SpectrumTask(const Scenario& scenario, int slots)
    : scenario_{scenario},
      n_{scenario.mission.uav.count},
      m_{scenario.radio.channels},
      slots_{slots} {
  rssi_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(m_), 0.0f);
  reset(scenario_.run.seed);
}

learning::TaskSpec SpectrumTask::spec() const {
  learning::TaskSpec s;
  s.num_agents = n_;
  s.obs_dim = m_;
  s.state_dim = n_ * m_;
  s.num_actions = m_;
  s.max_steps = slots_;
  return s;
}

void SpectrumTask::reset(std::uint64_t seed) {
  // A fresh kernel and engine per episode: every random stream of the episode (fading,
  // jammer hops, positions, phases) then derives from `seed` alone.
  const des::SeedTree seeds(seed);
  // learning.spectrum_jammer_counts: this episode's count, from its own stream.
  radio::RadioConfig radio = scenario_.radio;
  const std::vector<int>& counts = scenario_.learning.spectrum_jammer_counts;
  if (!counts.empty()) {
    des::Rng pick = seeds.stream("task.spectrum.jammer_count");
    radio.jammer.count = counts[static_cast<std::size_t>(pick.uniform_int(counts.size()))];
  }
  engine_.reset();
  kernel_ = std::make_unique<des::Kernel>(256);
  engine_ =
      std::make_unique<radio::SlotEngine>(*kernel_, radio, static_cast<std::size_t>(n_), seeds);
  engine_->set_policy(policy_);
  des::Rng pos = seeds.stream("task.spectrum.positions");
  std::vector<radio::UavPosition> p(static_cast<std::size_t>(n_));
  for (auto& u : p) {
    u = radio::UavPosition{pos.uniform(0, scenario_.mission.area.width_m),
                           pos.uniform(0, scenario_.mission.area.height_m),
                           scenario_.mission.uav.altitude_m};
  }
  engine_->set_uav_positions(p);
  des::Rng phase_rng = seeds.stream("radio.jammer_phases");
  const std::vector<int> phases = radio::jammer_start_channels(radio, phase_rng);
  engine_->start_jammers(kernel_->now(), phases);
  window_start_ = kernel_->now();
  slot_in_window_ = 0;
  // MODEL §5: the first observation is a slot without UAV transmissions, which is also the
  // first window's sensing slot when there is one.
  set_rssi(engine_->step_idle_slot());
  step_ = 0;
  rate_sum_ = free_sum_ = 0;
  jammed_ = collided_ = switches_ = 0;
}

void SpectrumTask::set_rssi(const radio::SlotResult& r) {
  for (std::size_t k = 0; k < rssi_.size(); ++k) {
    rssi_[k] = static_cast<float>((r.rssi_dbm[k] + 100.0) / 100.0);
  }
}

void SpectrumTask::open_window() {
  // The next window one search cycle after the last (the co-simulation's T2 of the next
  // cycle); the kernel runs the jammers up to it (hop by hop or in one step).
  window_start_ = window_start_ + des::Time::from_seconds(scenario_.mission.timing.cycle_s);
  kernel_->run_until(window_start_);
  slot_in_window_ = 0;
  if (scenario_.radio.sensing_slot) set_rssi(engine_->step_idle_slot());
}

learning::StepOutcome SpectrumTask::step(std::span<const int> actions, std::span<float> rewards) {
  ++slot_in_window_;
  policy_.set(actions);
  const radio::SlotResult& r = engine_->step_slot();
  const auto free = engine_->free_rate_bps();
  const double penalty = scenario_.radio.switch_penalty;
  for (std::size_t i = 0; i < r.uavs.size(); ++i) {
    const radio::UavSlotResult& u = r.uavs[i];
    const double rel = free[i] > 0 ? u.rate_bps / free[i] : 0.0;
    // MODEL §5: r_i = (1 - varsigma_i) R_i; the first slot of an episode has no previous channel.
    rewards[i] = static_cast<float>((u.switched && step_ > 0 ? 1.0 - penalty : 1.0) * rel);
    rate_sum_ += u.rate_bps;
    free_sum_ += free[i];
    jammed_ += u.jammed;
    collided_ += u.collided;
    switches_ += (u.switched && step_ > 0);
  }
  set_rssi(r);
  ++step_;
  const bool truncated = step_ >= slots_;
  // After a window's last slot the next observation is the next window's sensing slot.
  if (scenario_.learning.spectrum_windows && slot_in_window_ == scenario_.radio.upload_slots &&
      !truncated) {
    open_window();
  }
  return learning::StepOutcome{false, truncated};
}

void SpectrumTask::observation(int agent, std::span<float> out) const {
  const auto row = rssi_.begin() + static_cast<std::ptrdiff_t>(agent) * m_;
  std::copy(row, row + m_, out.begin());
}

void SpectrumTask::action_mask(int /*agent*/, std::span<std::uint8_t> out) const {
  std::fill(out.begin(), out.end(), std::uint8_t{1});
}

void SpectrumTask::state(std::span<float> out) const {
  std::copy(rssi_.begin(), rssi_.end(), out.begin());
}

void SpectrumTask::episode_metrics(std::vector<learning::Metric>& out) const {
  const double uav_slots = double(step_) * n_;
  assign_metrics(out, {{"genie_fraction", free_sum_ > 0 ? rate_sum_ / free_sum_ : 0.0},
         {"mean_sum_rate_mbps", step_ > 0 ? rate_sum_ / step_ / 1e6 : 0.0},
         {"jammed_fraction", uav_slots > 0 ? double(jammed_) / uav_slots : 0.0},
         {"collided_fraction", uav_slots > 0 ? double(collided_) / uav_slots : 0.0},
         {"switches_per_slot", step_ > 0 ? double(switches_) / step_ : 0.0}});
}

// ---- SearchTask -----------------------------------------------------------------------------

SearchTask::SearchTask(const Scenario& scenario)
    : scenario_{scenario},
      time_cost_{scenario.learning.search_time_cost},
      shaping_{scenario.learning.search_shaping},
      reward_scale_{1.0},
      kernel_{1024},
      teacher_{mission::make_search_policy(scenario.learning.imitation_teacher,
                                           scenario.mission.rollout)} {
  if (!scenario.learning.anchor_teacher.empty()) {
    anchor_teacher_ =
        mission::make_search_policy(scenario.learning.anchor_teacher, scenario.mission.rollout);
  }
  mission_ = std::make_unique<mission::SearchMission>(kernel_, scenario_.mission, link_, policy_);
  // A UAV's footprint holds |footprint| cells, each worth at most 1 of uncertainty: scale the
  // team's drop so one full footprint of fresh information is worth about 1.
  reward_scale_ = 1.0 / (double(scenario_.mission.uav.count) *
                         double(std::max<std::size_t>(1, mission_->footprint().offsets.size())));
  actions_.resize(static_cast<std::size_t>(scenario_.mission.uav.count));
  reset(scenario_.run.seed);
}

learning::MapShape SearchTask::observation_map(const mission::Grid& grid, SearchObsLayout layout) {
  const int channels = layout.kind == SearchObs::kMap ? 1
                       : !layout.teammates            ? 2
                       : layout.headings              ? 6
                                                      : 4;
  return learning::MapShape{grid.ny, grid.nx, channels};
}

std::optional<SearchObsLayout> SearchTask::layout_of(int channels) {
  switch (channels) {
    case 1: return SearchObsLayout{SearchObs::kMap, false};
    case 2: return SearchObsLayout{SearchObs::kEgo, false};
    case 4: return SearchObsLayout{SearchObs::kEgo, true};
    case 6:
      return SearchObsLayout{SearchObs::kEgo, true, true};
    default: return std::nullopt;
  }
}

learning::MapShape SearchTask::state_map(const mission::Grid& grid, SearchObs obs, int uavs) {
  return learning::MapShape{grid.ny, grid.nx, obs == SearchObs::kEgo ? 2 * uavs : 1};
}

int SearchTask::observation_size(const mission::Grid& grid, SearchObsLayout layout) {
  return observation_map(grid, layout).size() + 2 + mission::kHeadingCount;
}

learning::TaskSpec SearchTask::spec() const {
  const mission::Grid& g = mission_->grid();
  const int n = scenario_.mission.uav.count;
  learning::TaskSpec s;
  s.num_agents = n;
  s.obs_dim = observation_size(g, SearchObsLayout::of(scenario_.learning));
  s.state_map = state_map(g, scenario_.learning.search_obs, n);
  s.state_dim = s.state_map.size() + n * (2 + mission::kHeadingCount);
  s.num_actions = mission::kActionCount;
  s.obs_map = observation_map(g, SearchObsLayout::of(scenario_.learning));
  s.max_steps = scenario_.mission.max_cycles;
  return s;
}

void SearchTask::reset(std::uint64_t seed) {
  mission_->start_episode(des::SeedTree(seed));
  teacher_->begin_episode(mission_->view());  // as the mission does for its own policy
  if (anchor_teacher_) anchor_teacher_->begin_episode(mission_->view());
  mission_->run_cycle();  // cycle 0 sensed: the first decision's view
  potential_ = potential();
}

double SearchTask::shaping_potential(const mission::Grid& grid, const mission::TpmModel& model,
                                     const mission::Tpm& gtpm,
                                     std::span<const mission::UavState> uavs, double coef) {
  if (coef == 0 || uavs.empty()) return 0;
  double sum = 0;
  bool any = false;
  for (const mission::UavState& u : uavs) {
    int best = grid.nx + grid.ny;
    for (int y = 0; y < grid.ny; ++y) {
      for (int x = 0; x < grid.nx; ++x) {
        if (mission::is_resolved(gtpm.q[static_cast<std::size_t>(grid.index({x, y}))], model)) continue;
        any = true;
        best = std::min(best, std::max(std::abs(x - u.cell.x), std::abs(y - u.cell.y)));
      }
    }
    sum += best;
  }
  if (!any) return 0;  // every cell resolved: the terminal state's potential is 0
  return -coef * sum / double(uavs.size()) / double(std::max(grid.nx, grid.ny));
}

double SearchTask::potential() const {
  return shaping_potential(mission_->grid(), mission_->model(), mission_->gtpm(), mission_->uavs(),
                           shaping_);
}

learning::StepOutcome SearchTask::step(std::span<const int> actions, std::span<float> rewards) {
  for (std::size_t i = 0; i < actions_.size(); ++i) {
    actions_[i] = static_cast<mission::Action>(actions[i]);
  }
  policy_.set_actions(actions_);
  mission_->run_cycle();
  const mission::CycleResult& r = mission_->last_result();
  double shaped = 0;
  if (shaping_ != 0) {
    const double next = r.terminated ? 0.0 : potential();
    shaped = kShapingGamma * next - potential_;
    potential_ = next;
  }
  const auto reward = static_cast<float>(r.uncertainty_drop * reward_scale_ - time_cost_ + shaped);
  std::fill(rewards.begin(), rewards.end(), reward);
  return learning::StepOutcome{r.terminated, r.truncated && !r.terminated};
}

bool SearchTask::reference_actions(std::span<int> out) { return teach(*teacher_, out); }

bool SearchTask::anchor_actions(std::span<int> out) {
  return teach(anchor_teacher_ ? *anchor_teacher_ : *teacher_, out);
}

bool SearchTask::teach(mission::SearchPolicy& teacher, std::span<int> out) {
  teacher_actions_.resize(actions_.size());
  teacher.choose(mission_->view(), teacher_actions_);
  for (std::size_t i = 0; i < teacher_actions_.size(); ++i) {
    out[i] = static_cast<int>(teacher_actions_[i]);
  }
  return true;
}

namespace {

// The ego view of `tpm` from `cell` into channels c0, c0 + 1 of an HWC map with `channels`
// channels: window cell (row, col) sits at offset (col - cx, row - cy) from the UAV; the
// coarse channel averages the 2 x 2 block at twice the offset, covering offsets -2c .. 2c + 1.
// A cell shows the work left in it: 0 once resolved (or outside the area), else
// 0.5 + u / 2, so that every unresolved cell stands out from the resolved ones (u alone
// would not: a resolved filler cell has u = 0.053, a blob's corner cell 0.062).
void write_ego_view(const mission::Grid& grid, const mission::TpmModel& model,
                    const mission::Tpm& tpm, mission::Cell cell, int channels, int c0,
                    std::span<float> out) {
  const auto u = [&](int x, int y) {
    const mission::Cell c{x, y};
    if (!grid.contains(c)) return 0.0;
    const double q = tpm.q[static_cast<std::size_t>(grid.index(c))];
    return mission::is_resolved(q, model) ? 0.0 : 0.5 + 0.5 * mission::uncertainty(q, model);
  };
  const int cx = grid.nx / 2, cy = grid.ny / 2;
  std::size_t o = static_cast<std::size_t>(c0);
  for (int row = 0; row < grid.ny; ++row) {
    for (int col = 0; col < grid.nx; ++col, o += static_cast<std::size_t>(channels)) {
      const int dx = col - cx, dy = row - cy;
      out[o] = static_cast<float>(u(cell.x + dx, cell.y + dy));
      const int x0 = cell.x + 2 * dx, y0 = cell.y + 2 * dy;
      out[o + 1] = static_cast<float>(
          0.25 * (u(x0, y0) + u(x0 + 1, y0) + u(x0, y0 + 1) + u(x0 + 1, y0 + 1)));
    }
  }
}

// A UAV's cell (x / N_x, y / N_y) and last heading one-hot; returns the index after them.
std::size_t write_pose(const mission::Grid& grid, const mission::UavState& uav, std::size_t o,
                       std::span<float> out) {
  out[o++] = static_cast<float>(uav.cell.x) / static_cast<float>(grid.nx);
  out[o++] = static_cast<float>(uav.cell.y) / static_cast<float>(grid.ny);
  for (int d = 0; d < mission::kHeadingCount; ++d) out[o++] = d == uav.last_heading ? 1.0f : 0.0f;
  return o;
}

// Channels c0 (fine) and c0 + 1 (coarse) of an HWC map with `channels` channels: a cell of
// each of `uavs` other than `agent`, seen from uavs[agent], in the windows of write_ego_view:
// the teammate's own cell, or with `heading` the cell it reaches next on its last heading
// (none when that is outside the area). Fine: 1 at window cell (cx + dx, cy + dy) for a cell
// at offset (dx, dy); coarse: 1/4 at window cell (cx + floor(dx / 2), cy + floor(dy / 2)),
// the block that holds it.
void write_teammates(const mission::Grid& grid, std::span<const mission::UavState> uavs, int agent,
                     bool heading, int channels, int c0, std::span<float> out) {
  const auto n = static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny);
  const auto ch = static_cast<std::size_t>(channels);
  for (std::size_t k = 0; k < n; ++k) out[k * ch + static_cast<std::size_t>(c0)] = out[k * ch + static_cast<std::size_t>(c0) + 1] = 0.0f;
  const mission::Cell me = uavs[static_cast<std::size_t>(agent)].cell;
  const int cx = grid.nx / 2, cy = grid.ny / 2;
  const auto floor_half = [](int v) { return v >= 0 ? v / 2 : -((-v + 1) / 2); };
  for (std::size_t j = 0; j < uavs.size(); ++j) {
    if (static_cast<int>(j) == agent) continue;
    const mission::Cell at =
        heading ? mission::step(uavs[j].cell, uavs[j].last_heading) : uavs[j].cell;
    if (!grid.contains(at)) continue;
    const int dx = at.x - me.x, dy = at.y - me.y;
    const int col = cx + dx, row = cy + dy;
    if (col >= 0 && col < grid.nx && row >= 0 && row < grid.ny) {
      out[static_cast<std::size_t>(row * grid.nx + col) * ch + static_cast<std::size_t>(c0)] = 1.0f;
    }
    const int bcol = cx + floor_half(dx), brow = cy + floor_half(dy);
    if (bcol >= 0 && bcol < grid.nx && brow >= 0 && brow < grid.ny) {
      out[static_cast<std::size_t>(brow * grid.nx + bcol) * ch + static_cast<std::size_t>(c0) + 1] += 0.25f;
    }
  }
}

}  // namespace

void SearchTask::write_observation(const mission::Grid& grid, const mission::TpmModel& model,
                                   const mission::Tpm& ltpm, std::span<const mission::UavState> uavs,
                                   int agent, SearchObsLayout layout, std::span<float> out) {
  const std::size_t cells = ltpm.q.size();
  const mission::UavState& uav = uavs[static_cast<std::size_t>(agent)];
  const learning::MapShape map = observation_map(grid, layout);
  if (layout.kind == SearchObs::kMap) {
    for (std::size_t k = 0; k < cells; ++k) {
      out[k] = static_cast<float>(mission::probability_from_log_odds(ltpm.q[k]));
    }
  } else {
    write_ego_view(grid, model, ltpm, uav.cell, map.channels, 0, out);
    if (layout.teammates) write_teammates(grid, uavs, agent, false, map.channels, 2, out);
    if (layout.headings) write_teammates(grid, uavs, agent, true, map.channels, 4, out);
  }
  write_pose(grid, uav, static_cast<std::size_t>(map.size()), out);
}

void SearchTask::observation(int agent, std::span<float> out) const {
  const auto i = static_cast<std::size_t>(agent);
  write_observation(mission_->grid(), mission_->model(), mission_->ltpms()[i], mission_->uavs(), agent,
                    SearchObsLayout::of(scenario_.learning), out);
}

void SearchTask::action_mask(int agent, std::span<std::uint8_t> out) const {
  const mission::ActionMask mask = mission_->masks()[static_cast<std::size_t>(agent)];
  for (int a = 0; a < mission::kActionCount; ++a) {
    out[static_cast<std::size_t>(a)] = (mask.bits >> a) & 1u;
  }
}

void SearchTask::state(std::span<float> out) const {
  const mission::Grid& grid = mission_->grid();
  const mission::Tpm& g = mission_->gtpm();
  const auto& uavs = mission_->uavs();
  if (scenario_.learning.search_obs == SearchObs::kMap) {
    for (std::size_t k = 0; k < g.q.size(); ++k) {
      out[k] = static_cast<float>(mission::probability_from_log_odds(g.q[k]));
    }
  } else {
    const int channels = 2 * static_cast<int>(uavs.size());
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      write_ego_view(grid, mission_->model(), g, uavs[i].cell, channels, 2 * static_cast<int>(i), out);
    }
  }
  std::size_t o = static_cast<std::size_t>(state_map(grid, scenario_.learning.search_obs,
                                                     static_cast<int>(uavs.size())).size());
  for (const mission::UavState& u : uavs) o = write_pose(grid, u, o, out);
}

void SearchTask::episode_metrics(std::vector<learning::Metric>& out) const {
  const mission::EpisodeSummary s = mission_->summary();
  assign_metrics(out, {{"cycles", double(s.cycles)},
         {"coverage", s.final_coverage},
         {"completed", s.cycles_to_completion ? 1.0 : 0.0},
         {"targets_found", double(s.targets_found)},
         {"wrongly_cleared", double(s.targets_wrongly_cleared)}});
}

learning::TrainerConfig trainer_config(const LearningConfig& lc, std::string_view task,
                                       learning::Algorithm algorithm, int episodes) {
  learning::TrainerConfig cfg;
  cfg.algorithm = algorithm;
  cfg.episodes = episodes;
  // MODEL §1/§5 learning rates and the paper's network shapes, from [learning].
  if (task == "spectrum") {
    cfg.ppo.actor.hidden = cfg.ppo.critic.hidden = lc.spectrum_hidden;
    cfg.ppo.actor_lr = lc.spectrum_actor_lr;
    cfg.ppo.critic_lr = lc.spectrum_critic_lr;
  } else {
    cfg.ppo.actor.conv_channels = cfg.ppo.critic.conv_channels = lc.search_conv;
    cfg.ppo.actor.hidden = cfg.ppo.critic.hidden = lc.search_hidden;
    cfg.ppo.actor_lr = lc.search_actor_lr;
    cfg.ppo.critic_lr = lc.search_critic_lr;
  }
  cfg.ppo.share_parameters = lc.share_parameters;
  cfg.imitation_episodes = lc.imitation_episodes;
  cfg.imitation_memory = lc.imitation_memory;
  cfg.imitation_anchor = lc.imitation_anchor;
  cfg.ppo.centralized_critic = cfg.algorithm == learning::Algorithm::kMappo;
  cfg.qmix.mixer = cfg.algorithm == learning::Algorithm::kQmix;
  cfg.qmix.agent = cfg.ppo.actor;
  // The learners' hyperparameters, from [learning] (validated with the scenario).
  cfg.ppo.gamma = cfg.qmix.gamma = lc.gamma;
  cfg.ppo.adam_eps = cfg.qmix.adam_eps = lc.adam_eps;
  cfg.ppo.gae_lambda = lc.ppo_gae_lambda;
  cfg.ppo.clip = lc.ppo_clip;
  cfg.ppo.epochs = lc.ppo_epochs;
  cfg.ppo.minibatches = lc.ppo_minibatches;
  cfg.ppo.entropy_coef = lc.ppo_entropy_coef;
  cfg.ppo.value_loss_coef = lc.ppo_value_loss_coef;
  cfg.ppo.max_grad_norm = lc.ppo_max_grad_norm;
  cfg.qmix.lr = lc.q_lr;
  cfg.qmix.buffer_steps = lc.q_buffer_steps;
  cfg.qmix.batch_size = lc.q_batch_size;
  cfg.qmix.update_every = lc.q_update_every;
  cfg.qmix.minibatches = lc.q_minibatches;
  cfg.qmix.learning_starts = lc.q_learning_starts;
  cfg.qmix.target_update_steps = lc.q_target_update_steps;
  cfg.qmix.epsilon_start = lc.q_epsilon_start;
  cfg.qmix.epsilon_finish = lc.q_epsilon_finish;
  cfg.qmix.epsilon_anneal_episodes =
      static_cast<int>(std::lround(lc.q_epsilon_anneal * static_cast<double>(episodes)));
  cfg.qmix.double_q = lc.q_double;
  cfg.qmix.max_grad_norm = lc.q_max_grad_norm;
  cfg.qmix.mixer_embed = lc.q_mixer_embed;
  cfg.qmix.hypernet_embed = lc.q_hypernet_embed;
  return cfg;
}

}  // namespace cosearch::scenarios
