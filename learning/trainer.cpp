#include "learning/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "core/assert.h"
#include "learning/error.h"
#include "learning/parallel.h"
#include "learning/rng.h"

namespace cosearch::learning {

namespace {


PpoConfig ppo_config(const TrainerConfig& c) {
  PpoConfig p = c.ppo;
  p.centralized_critic = c.algorithm == Algorithm::kMappo;
  return p;
}

// What a run sets on its freshly built learner, in train() as in replay_updates(): the
// imitation's memory, the anchor, and the warm start's actors.
void set_up(Ppo& ppo, const TrainerConfig& c) {
  ppo.set_imitation_memory(c.imitation_memory);
  ppo.set_anchor(c.imitation_anchor);
  if (!c.init_policy.empty()) init_actors(c.init_policy, ppo);
}

QmixConfig qmix_config(const TrainerConfig& c) {
  QmixConfig q = c.qmix;
  q.mixer = c.algorithm == Algorithm::kQmix;
  return q;
}

using Clock = std::chrono::steady_clock;

/// The parallel environments, their current inputs in [e][i][...] layout, and the
/// bookkeeping of running episodes.
class Envs {
 public:
  Envs(const TaskFactory& factory, int count, std::uint64_t seed) : seed_{seed} {
    for (int e = 0; e < count; ++e) tasks_.push_back(factory(e));
    spec_ = tasks_.at(0)->spec();
    for (const auto& t : tasks_) {
      if (!(t->spec() == spec_)) throw Error("task factory: environments differ in shape");
    }
    const auto n = static_cast<std::size_t>(spec_.num_agents);
    const auto e = static_cast<std::size_t>(count);
    obs_.resize(e * n * spec_.obs_dim);
    mask_.resize(e * n * spec_.num_actions);
    state_.resize(e * spec_.state_dim);
    ret_.assign(e, 0.0);
    steps_.assign(e, 0);
    for (int k = 0; k < count; ++k) reset(k);
  }

  const TaskSpec& spec() const { return spec_; }
  int count() const { return static_cast<int>(tasks_.size()); }
  StepBatch batch() const { return StepBatch{count(), obs_, mask_, state_}; }
  std::span<const float> obs(int e) const { return span_of(obs_, e, agents() * spec_.obs_dim); }
  std::span<const std::uint8_t> mask(int e) const {
    return span_of(mask_, e, agents() * spec_.num_actions);
  }
  std::span<const float> state(int e) const { return span_of(state_, e, spec_.state_dim); }
  /// Env e's reference actions now (Task::reference_actions, or Task::anchor_actions for the
  /// anchor's labels); throws when it has none.
  void reference(int e, std::span<std::int32_t> out, bool anchor = false) {
    reference_.resize(out.size());
    Task& task = *tasks_[static_cast<std::size_t>(e)];
    if (!(anchor ? task.anchor_actions(reference_) : task.reference_actions(reference_))) {
      throw Error(
          "trainer: imitation_episodes and imitation_anchor need a task with a teacher (a "
          "reference policy), and this one has none");
    }
    std::copy(reference_.begin(), reference_.end(), out.begin());
  }

  /// Steps env e; accumulates the episode return; refreshes the inputs (final ones if done).
  StepOutcome step(int e, std::span<const std::int32_t> actions, std::span<float> rewards) {
    actions_.assign(actions.begin(), actions.end());
    StepOutcome out = tasks_[static_cast<std::size_t>(e)]->step(actions_, rewards);
    double mean = 0;
    for (float r : rewards) mean += r;
    ret_[static_cast<std::size_t>(e)] += mean / agents();
    ++steps_[static_cast<std::size_t>(e)];
    if (!out.done() && steps_[static_cast<std::size_t>(e)] >= spec_.max_steps &&
        spec_.max_steps > 0) {
      out.truncated = true;  // the step limit, in case the task does not flag it itself
    }
    observe(e);
    return out;
  }

  /// Reports the episode of env e that just ended, then starts the next one.
  EpisodeReport finish(int e, bool terminated, std::int64_t index, double wall_s) {
    EpisodeReport rep;
    rep.episode = index;
    rep.env = e;
    rep.reward = ret_[static_cast<std::size_t>(e)];
    rep.steps = steps_[static_cast<std::size_t>(e)];
    rep.mean_reward = rep.steps > 0 ? rep.reward / rep.steps : 0.0;
    rep.terminated = terminated;
    rep.wall_s = wall_s;
    tasks_[static_cast<std::size_t>(e)]->episode_metrics(rep.metrics);
    reset(e);
    return rep;
  }

 private:
  int agents() const { return spec_.num_agents; }
  template <class V>
  static std::span<const typename V::value_type> span_of(const V& v, int e, int w) {
    return std::span<const typename V::value_type>(v).subspan(static_cast<std::size_t>(e) * w,
                                                              static_cast<std::size_t>(w));
  }
  void reset(int e) {
    Task& t = *tasks_[static_cast<std::size_t>(e)];
    t.reset(core::episode_seed(seed_, started_++));  // episode k of seed S, as cosearch run's
    ret_[static_cast<std::size_t>(e)] = 0;
    steps_[static_cast<std::size_t>(e)] = 0;
    observe(e);
  }
  void observe(int e) {
    Task& t = *tasks_[static_cast<std::size_t>(e)];
    const auto n = static_cast<std::size_t>(agents());
    const auto ue = static_cast<std::size_t>(e);
    for (std::size_t i = 0; i < n; ++i) {
      t.observation(static_cast<int>(i),
                    std::span<float>(obs_).subspan((ue * n + i) * spec_.obs_dim, spec_.obs_dim));
      t.action_mask(static_cast<int>(i), std::span<std::uint8_t>(mask_).subspan(
                                             (ue * n + i) * spec_.num_actions, spec_.num_actions));
    }
    t.state(std::span<float>(state_).subspan(ue * spec_.state_dim, spec_.state_dim));
  }

  std::vector<std::unique_ptr<Task>> tasks_;
  TaskSpec spec_;
  std::uint64_t seed_;
  std::uint64_t started_ = 0;
  std::vector<float> obs_, state_;
  std::vector<std::uint8_t> mask_;
  std::vector<double> ret_;
  std::vector<int> steps_;
  std::vector<int> actions_;
  std::vector<int> reference_;
};

// Episodes that ended within rollout r (each env's terminal or truncating step).
std::int64_t episodes_ended(const Rollout& r) {
  std::int64_t n = 0;
  for (std::size_t k = 0; k < r.terminated.size(); ++k) {
    n += (r.terminated[k] != 0 || r.truncated[k] != 0) ? 1 : 0;
  }
  return n;
}

// Copies env e's current inputs into [t][e] of the rollout (or last_* when t < 0).
void record_inputs(Rollout& r, const Envs& envs, int t, int e) {
  const TaskSpec& s = r.spec;
  const std::size_t n = static_cast<std::size_t>(s.num_agents);
  auto obs = envs.obs(e);
  auto mask = envs.mask(e);
  auto state = envs.state(e);
  if (t >= 0) {
    std::copy(obs.begin(), obs.end(), r.obs.begin() + static_cast<std::ptrdiff_t>(r.agent_index(t, e, 0) * s.obs_dim));
    std::copy(mask.begin(), mask.end(), r.mask.begin() + static_cast<std::ptrdiff_t>(r.agent_index(t, e, 0) * s.num_actions));
    std::copy(state.begin(), state.end(), r.state.begin() + static_cast<std::ptrdiff_t>(r.env_index(t, e) * s.state_dim));
  } else {
    const auto ue = static_cast<std::size_t>(e);
    std::copy(obs.begin(), obs.end(), r.last_obs.begin() + static_cast<std::ptrdiff_t>(ue * n * s.obs_dim));
    std::copy(mask.begin(), mask.end(), r.last_mask.begin() + static_cast<std::ptrdiff_t>(ue * n * s.num_actions));
    std::copy(state.begin(), state.end(), r.last_state.begin() + static_cast<std::ptrdiff_t>(ue * s.state_dim));
  }
}

// Pure imitation (every episode imitates, TrainerConfig::imitation_episodes): nothing reads the
// critics, so they are neither evaluated nor trained; the actors come out the same.
bool trains_critics(const TrainerConfig& cfg) { return cfg.imitation_episodes < cfg.episodes; }

TrainResult train_ppo(const TaskFactory& factory, const TrainerConfig& cfg,
                      const EpisodeCallback& on_episode, TraceStore* store) {
  const auto start = Clock::now();
  auto wall = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  Envs envs(factory, cfg.num_envs, cfg.seed);
  const TaskSpec spec = envs.spec();
  const int n = spec.num_agents;
  const int steps = cfg.rollout_steps > 0 ? cfg.rollout_steps : spec.max_steps;
  if (steps <= 0) throw Error("trainer: rollout_steps is 0 and the task has no max_steps");
  Ppo ppo(spec, ppo_config(cfg), cfg.seed);
  set_up(ppo, cfg);
  Rollout r, back;
  r.resize(steps, envs.count(), spec);
  const auto ei = static_cast<std::size_t>(envs.count()) * n;
  std::vector<float> cur_values(ei), rewards(static_cast<std::size_t>(n));
  const bool critics = trains_critics(cfg);
  auto evaluate = [&](std::span<float> out) {
    if (critics) {
      ppo.values(envs.batch(), out);
    } else {
      std::fill(out.begin(), out.end(), 0.0f);
    }
  };
  evaluate(cur_values);
  TrainResult res;
  res.setup_s = wall();
  std::int64_t next_save = cfg.save_every;
  std::vector<int> ended;
  ended.reserve(static_cast<std::size_t>(envs.count()));
  PpoStats last{};
  // Imitation (TrainerConfig::imitation_episodes): the actions executed, when they differ from
  // the labels in r.action, and the stream that mixes teacher and learner.
  std::vector<std::int32_t> executed(ei);
  Rng mix_rng{core::stream_seed(cfg.seed, "trainer.imitation_mix")};
  while (res.episodes < cfg.episodes) {
    const bool imitating = res.episodes < cfg.imitation_episodes;
    const bool anchored = !imitating && cfg.imitation_anchor > 0;
    for (int t = 0; t < steps; ++t) {
      const std::size_t base = r.agent_index(t, 0, 0);
      for (int e = 0; e < envs.count(); ++e) record_inputs(r, envs, t, e);
      std::span<std::int32_t> acts(r.action.data() + base, ei);
      ppo.act(envs.batch(), acts, std::span<float>(r.log_prob.data() + base, ei), {});
      std::copy(cur_values.begin(), cur_values.end(), r.value.begin() + static_cast<std::ptrdiff_t>(base));
      const std::int32_t* act_from = r.action.data() + base;
      if (anchored) {
        // PPO executes its own actions; the teacher labels them for the anchor term.
        for (int e = 0; e < envs.count(); ++e) {
          envs.reference(e,
                         std::span<std::int32_t>(r.label).subspan(r.agent_index(t, e, 0),
                                                                  static_cast<std::size_t>(n)),
                         true);
        }
      }
      if (imitating) {
        // Label every step with the teacher's actions; execute them with probability beta.
        std::copy(acts.begin(), acts.end(), executed.begin());
        const double beta = 1.0 - static_cast<double>(res.episodes) / cfg.imitation_episodes;
        for (int e = 0; e < envs.count(); ++e) {
          const auto eb = static_cast<std::size_t>(e) * static_cast<std::size_t>(n);
          envs.reference(e, acts.subspan(eb, static_cast<std::size_t>(n)));
          if (mix_rng.uniform() < beta) {
            std::copy_n(acts.begin() + static_cast<std::ptrdiff_t>(eb), n,
                        executed.begin() + static_cast<std::ptrdiff_t>(eb));
          }
        }
        act_from = executed.data();
      }
      ended.clear();
      for (int e = 0; e < envs.count(); ++e) {
        const std::size_t eb = r.agent_index(t, e, 0);
        const std::size_t xb = eb - base;
        const StepOutcome o = envs.step(
            e, std::span<const std::int32_t>(act_from + xb, static_cast<std::size_t>(n)), rewards);
        std::copy(rewards.begin(), rewards.end(), r.reward.begin() + static_cast<std::ptrdiff_t>(eb));
        r.terminated[r.env_index(t, e)] = o.terminated ? 1 : 0;
        r.truncated[r.env_index(t, e)] = o.truncated && !o.terminated ? 1 : 0;
        if (o.done()) ended.push_back(e);
        ++res.env_steps;
      }
      // The critic on the inputs after the step (final ones for ended episodes).
      evaluate(std::span<float>(r.next_value.data() + base, ei));
      std::copy_n(r.next_value.begin() + static_cast<std::ptrdiff_t>(base), ei, cur_values.begin());
      if (t + 1 == steps) {
        for (int e = 0; e < envs.count(); ++e) record_inputs(r, envs, -1, e);
      }
      for (int e : ended) {
        EpisodeReport rep = envs.finish(e, r.terminated[r.env_index(t, e)] != 0, res.episodes, wall());
        rep.updates = res.updates;
        rep.ppo = last;
        rep.imitation = imitating;
        if (res.episodes < cfg.episodes && on_episode) on_episode(rep);
        ++res.episodes;
      }
      if (!ended.empty()) evaluate(cur_values);
    }
    if (store != nullptr) {
      const std::int64_t id = store->write_rollout(r);
      store->read_rollout(id, back);
      last = imitating ? ppo.imitate(back, critics) : ppo.update(back);
    } else {
      last = imitating ? ppo.imitate(r, critics) : ppo.update(r);
    }
    ++res.updates;
    if (cfg.save_every > 0 && !cfg.checkpoint_path.empty() && res.episodes >= next_save) {
      write_checkpoint(cfg.checkpoint_path, cfg.algorithm, &ppo, nullptr);
      while (next_save <= res.episodes) next_save += cfg.save_every;
    }
    if (cfg.stop_requested && res.episodes < cfg.episodes && cfg.stop_requested()) {
      res.stopped = true;
      break;
    }
  }
  if (!cfg.checkpoint_path.empty()) write_checkpoint(cfg.checkpoint_path, cfg.algorithm, &ppo, nullptr);
  // The last rollout may end more episodes than asked for; they are trained on, not reported.
  res.episodes = std::min<std::int64_t>(res.episodes, cfg.episodes);
  res.wall_s = wall();
  return res;
}

TrainResult train_qmix(const TaskFactory& factory, const TrainerConfig& cfg,
                       const EpisodeCallback& on_episode, TraceStore* store) {
  const auto start = Clock::now();
  auto wall = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  Envs envs(factory, cfg.num_envs, cfg.seed);
  const TaskSpec spec = envs.spec();
  const int n = spec.num_agents;
  Qmix qmix(spec, qmix_config(cfg), cfg.seed);
  // One episode under construction per env, grown step by step.
  std::vector<Rollout> ep(static_cast<std::size_t>(envs.count()));
  const int cap = spec.max_steps > 0 ? spec.max_steps : 1024;
  for (auto& x : ep) {
    x.resize(cap, 1, spec);
    x.steps = 0;
  }
  const auto ei = static_cast<std::size_t>(envs.count()) * n;
  std::vector<std::int32_t> actions(ei);
  std::vector<float> rewards(static_cast<std::size_t>(n));
  Rollout back;
  TrainResult res;
  res.setup_s = wall();
  std::int64_t next_save = cfg.save_every;
  double td_loss = 0;
  auto grow = [&](Rollout& x) {
    // Past the task's limit (a task without max_steps): double the capacity.
    Rollout bigger;
    bigger.resize(x.steps * 2, 1, spec);
    const int keep = x.steps;
    auto copy = [&](auto& dst, const auto& src) { std::copy(src.begin(), src.end(), dst.begin()); };
    copy(bigger.obs, x.obs); copy(bigger.state, x.state); copy(bigger.mask, x.mask);
    copy(bigger.action, x.action); copy(bigger.reward, x.reward);
    copy(bigger.terminated, x.terminated); copy(bigger.truncated, x.truncated);
    x = std::move(bigger);
    x.steps = keep;
  };
  while (res.episodes < cfg.episodes) {
    qmix.act(envs.batch(), actions);
    for (int e = 0; e < envs.count(); ++e) {
      Rollout& x = ep[static_cast<std::size_t>(e)];
      if (x.steps == static_cast<int>(x.terminated.size())) grow(x);
      const int t = x.steps;
      const int full = x.steps;
      x.steps = static_cast<int>(x.terminated.size());  // index as a full-size rollout
      Envs const& ce = envs;
      auto obs = ce.obs(e);
      auto mask = ce.mask(e);
      auto st = ce.state(e);
      std::copy(obs.begin(), obs.end(), x.obs.begin() + static_cast<std::ptrdiff_t>(x.agent_index(t, 0, 0) * spec.obs_dim));
      std::copy(mask.begin(), mask.end(), x.mask.begin() + static_cast<std::ptrdiff_t>(x.agent_index(t, 0, 0) * spec.num_actions));
      std::copy(st.begin(), st.end(), x.state.begin() + static_cast<std::ptrdiff_t>(x.env_index(t, 0) * spec.state_dim));
      const std::size_t eb = static_cast<std::size_t>(e) * n;
      for (int i = 0; i < n; ++i) x.action[x.agent_index(t, 0, i)] = actions[eb + static_cast<std::size_t>(i)];
      const StepOutcome o = envs.step(e, std::span<const std::int32_t>(actions.data() + eb, static_cast<std::size_t>(n)), rewards);
      ++res.env_steps;
      for (int i = 0; i < n; ++i) x.reward[x.agent_index(t, 0, i)] = rewards[static_cast<std::size_t>(i)];
      x.terminated[static_cast<std::size_t>(t)] = o.terminated ? 1 : 0;
      x.truncated[static_cast<std::size_t>(t)] = o.truncated && !o.terminated ? 1 : 0;
      x.steps = full + 1;
      if (!o.done()) continue;
      // Close the episode: final inputs, trim to its length, buffer (through the store).
      Rollout done;
      done.resize(x.steps, 1, spec);
      auto head = [&](auto& dst, const auto& src) {
        std::copy_n(src.begin(), dst.size(), dst.begin());
      };
      head(done.obs, x.obs); head(done.state, x.state); head(done.mask, x.mask);
      head(done.action, x.action); head(done.reward, x.reward);
      head(done.terminated, x.terminated); head(done.truncated, x.truncated);
      std::copy(obs.begin(), obs.end(), done.last_obs.begin());
      std::copy(mask.begin(), mask.end(), done.last_mask.begin());
      std::copy(st.begin(), st.end(), done.last_state.begin());
      if (store != nullptr) {
        store->read_rollout(store->write_rollout(done), back);
        qmix.add_episode(back);
      } else {
        qmix.add_episode(done);
      }
      x.steps = 0;
      EpisodeReport rep = envs.finish(e, o.terminated, res.episodes, wall());
      rep.updates = res.updates;
      rep.td_loss = td_loss;
      rep.epsilon = qmix.epsilon();
      if (res.episodes < cfg.episodes && on_episode) on_episode(rep);
      ++res.episodes;
      if (cfg.save_every > 0 && !cfg.checkpoint_path.empty() && res.episodes >= next_save) {
        write_checkpoint(cfg.checkpoint_path, cfg.algorithm, nullptr, &qmix);
        next_save += cfg.save_every;
      }
    }
    // The update rounds these environment steps call for (QmixConfig::update_every).
    if (qmix.train_due() > 0) td_loss = qmix.last_loss();
    res.updates = qmix.updates();
    if (cfg.stop_requested && res.episodes < cfg.episodes && cfg.stop_requested()) {
      res.stopped = true;
      break;
    }
  }
  if (!cfg.checkpoint_path.empty()) write_checkpoint(cfg.checkpoint_path, cfg.algorithm, nullptr, &qmix);
  // The last rollout may end more episodes than asked for; they are trained on, not reported.
  res.episodes = std::min<std::int64_t>(res.episodes, cfg.episodes);
  res.wall_s = wall();
  return res;
}

}  // namespace

TrainResult train(const TaskFactory& factory, const TrainerConfig& config,
                  const EpisodeCallback& on_episode, TraceStore* store) {
  if (config.num_envs < 1) throw Error("trainer: num_envs must be >= 1");
  if (config.episodes < 1) throw Error("trainer: episodes must be >= 1");
  if (config.imitation_episodes < 0) throw Error("trainer: imitation_episodes must be >= 0");
  if (config.imitation_memory < 0) throw Error("trainer: imitation_memory must be >= 0");
  if (config.imitation_episodes > 0 && !is_ppo(config.algorithm)) {
    throw Error("trainer: imitation_episodes needs MAPPO or IPPO");
  }
  if (!(config.imitation_anchor >= 0) || !std::isfinite(config.imitation_anchor)) {
    throw Error("trainer: imitation_anchor must be finite and >= 0");
  }
  if (config.imitation_anchor > 0 && !is_ppo(config.algorithm)) {
    throw Error("trainer: imitation_anchor needs MAPPO or IPPO");
  }
  if (!config.init_policy.empty() && !is_ppo(config.algorithm)) {
    throw Error("trainer: init_policy needs MAPPO or IPPO");
  }
  set_num_threads(config.threads);
  if (is_ppo(config.algorithm)) return train_ppo(factory, config, on_episode, store);
  return train_qmix(factory, config, on_episode, store);
}

void check_init_policy(const TrainerConfig& config, const TaskSpec& task) {
  if (config.init_policy.empty()) return;
  if (!is_ppo(config.algorithm)) throw Error("trainer: init_policy needs MAPPO or IPPO");
  TaskSpec theirs;
  PpoConfig theirs_cfg;
  read_ppo_header(config.init_policy, theirs, theirs_cfg);
  const std::string why = Ppo::actors_mismatch(task, ppo_config(config), theirs, theirs_cfg);
  if (!why.empty()) throw Error(why);
}

void replay_updates(const TaskSpec& task, const TrainerConfig& config, const TraceStore& store,
                    const std::string& checkpoint_path) {
  if (!is_ppo(config.algorithm)) throw Error("replay: only MAPPO and IPPO updates replay");
  set_num_threads(config.threads);
  Ppo ppo(task, ppo_config(config), config.seed);
  set_up(ppo, config);
  Rollout r;
  std::int64_t ended = 0;
  for (std::int64_t id = 0; id < store.rollout_count(); ++id) {
    store.read_rollout(id, r);
    if (ended < config.imitation_episodes) {
      ppo.imitate(r, trains_critics(config));
    } else {
      ppo.update(r);
    }
    ended += episodes_ended(r);
  }
  write_checkpoint(checkpoint_path, config.algorithm, &ppo, nullptr);
}

}  // namespace cosearch::learning
