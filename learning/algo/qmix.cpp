#include "learning/algo/qmix.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/assert.h"
#include "learning/error.h"
#include "learning/nn/categorical.h"

namespace cosearch::learning {

ConfigProblems validate(const QmixConfig& c) {
  ConfigProblems p;
  auto check = [&](bool ok, const char* key, double v, const char* what) {
    if (!ok) p.push_back({std::string("qmix.") + key, std::to_string(v), what});
  };
  check(c.mixer_embed >= 1, "mixer_embed", c.mixer_embed, "must be >= 1");
  check(c.hypernet_embed >= 1, "hypernet_embed", c.hypernet_embed, "must be >= 1");
  check(c.lr > 0, "lr", c.lr, "must be > 0");
  check(c.adam_eps > 0, "adam_eps", c.adam_eps, "must be > 0");
  check(c.max_grad_norm > 0, "max_grad_norm", c.max_grad_norm, "must be > 0");
  check(c.gamma >= 0 && c.gamma <= 1, "gamma", c.gamma, "must be in [0, 1]");
  check(c.buffer_steps >= 2, "buffer_steps", c.buffer_steps, "must be >= 2");
  check(c.batch_size >= 1, "batch_size", c.batch_size, "must be >= 1");
  check(c.update_every >= 1, "update_every", c.update_every, "must be >= 1");
  check(c.minibatches >= 0, "minibatches", c.minibatches, "must be >= 0");
  check(c.learning_starts >= 1 && c.learning_starts <= c.buffer_steps, "learning_starts",
        c.learning_starts, "must be in [1, buffer_steps]");
  check(c.target_update_steps >= 1, "target_update_steps", c.target_update_steps, "must be >= 1");
  check(c.epsilon_start >= 0 && c.epsilon_start <= 1, "epsilon_start", c.epsilon_start,
        "must be in [0, 1]");
  check(c.epsilon_finish >= 0 && c.epsilon_finish <= 1, "epsilon_finish", c.epsilon_finish,
        "must be in [0, 1]");
  check(c.epsilon_anneal_episodes >= 0, "epsilon_anneal_episodes", c.epsilon_anneal_episodes,
        "must be >= 0");
  return p;
}

NetSpec Qmix::agent_spec() const {
  const NetShape& s = cfg_.agent;
  return NetSpec{.input_dim = task_.obs_dim + (cfg_.share_parameters ? task_.num_agents : 0),
                 .map = s.conv_channels.empty() ? MapShape{} : task_.obs_map,
                 .conv_channels = s.conv_channels,
                 .hidden = s.hidden,
                 .output_dim = task_.num_actions,
                 .activation = s.activation,
                 .layer_norm = s.layer_norm,
                 .output_gain = 1.0};
}

Qmix::Qmix(const TaskSpec& task, const QmixConfig& config, std::uint64_t seed)
    : task_{task},
      cfg_{config},
      act_rng_{stream_seed(seed, "qmix.act")},
      update_rng_{stream_seed(seed, "qmix.update")},
      replay_{task, std::max(config.buffer_steps, 2)} {
  const ConfigProblems problems = validate(config);
  if (!problems.empty()) {
    throw Error(problems[0].key + " = " + problems[0].value + ": " + problems[0].what);
  }
  if (task.max_steps > 0 && config.buffer_steps < task.max_steps + 1) {
    throw Error("qmix.buffer_steps = " + std::to_string(config.buffer_steps) +
                ": must hold one whole episode, at least max_steps + 1 = " +
                std::to_string(task.max_steps + 1));
  }
  Rng init_rng{stream_seed(seed, "qmix.init")};
  const int nets = config.share_parameters ? 1 : task.num_agents;
  for (int k = 0; k < nets; ++k) {
    q_.emplace_back(agent_spec());
    q_.back().init(init_rng);
    q_target_.emplace_back(agent_spec());
    q_target_.back().copy_weights_from(q_.back());
  }
  if (config.mixer) {
    mixer_ =
        Mixer<float>(task.num_agents, task.state_dim, config.mixer_embed, config.hypernet_embed);
    mixer_.init(init_rng);
    mixer_target_ =
        Mixer<float>(task.num_agents, task.state_dim, config.mixer_embed, config.hypernet_embed);
    mixer_target_.copy_weights_from(mixer_);
  }
  collect_params();
  opt_ = Adam<float>(params_, AdamConfig{.lr = config.lr, .eps = config.adam_eps});
}

void Qmix::collect_params() {
  params_.clear();
  for (auto& n : q_) {
    for (Param<float>* p : n.params()) params_.push_back(p);
  }
  if (cfg_.mixer) {
    for (Param<float>* p : mixer_.params()) params_.push_back(p);
  }
}

double Qmix::epsilon() const {
  if (cfg_.epsilon_anneal_episodes == 0) return cfg_.epsilon_finish;
  const double f = std::min(1.0, static_cast<double>(episodes_) / cfg_.epsilon_anneal_episodes);
  return cfg_.epsilon_start + f * (cfg_.epsilon_finish - cfg_.epsilon_start);
}

void Qmix::agent_input(int k, const float* obs, int rows, MatrixF& out) const {
  const int n = task_.num_agents;
  const int d = task_.obs_dim;
  if (!cfg_.share_parameters) {
    out.resize(rows, d);
    for (int r = 0; r < rows; ++r) {
      std::copy_n(obs + (static_cast<std::size_t>(r) * n + k) * d, d, out.row(r).data());
    }
    return;
  }
  out.setZero(static_cast<Eigen::Index>(rows) * n, d + n);
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < n; ++i) {
      const auto row = static_cast<Eigen::Index>(r) * n + i;
      std::copy_n(obs + static_cast<std::size_t>(row) * d, d, out.row(row).data());
      out(row, d + i) = 1.0f;
    }
  }
}

void Qmix::act(const StepBatch& in, std::span<std::int32_t> actions) {
  const int n = task_.num_agents;
  const int na = task_.num_actions;
  const double eps = epsilon();
  for (std::size_t k = 0; k < q_.size(); ++k) {
    agent_input(static_cast<int>(k), in.obs.data(), in.envs, in_);
    q_[k].forward(in_, cache_);
    for (Eigen::Index j = 0; j < cache_.out.rows(); ++j) {
      const std::size_t s =
          cfg_.share_parameters ? static_cast<std::size_t>(j) : static_cast<std::size_t>(j) * n + k;
      const std::uint8_t* m = in.mask.data() + s * na;
      if (act_rng_.uniform() < eps) {
        int allowed = 0;
        for (int a = 0; a < na; ++a) allowed += m[a] != 0 ? 1 : 0;
        COSEARCH_ASSERT(allowed > 0, "Qmix::act: no allowed action");
        auto pick = static_cast<int>(act_rng_.uniform_int(static_cast<std::uint64_t>(allowed)));
        for (int a = 0; a < na; ++a) {
          if (m[a] != 0 && pick-- == 0) {
            actions[s] = a;
            break;
          }
        }
      } else {
        mask_ = Eigen::Map<const MaskMatrix>(m, 1, na);
        actions[s] = argmax_masked<float>(cache_.out.row(j), mask_, 0);
      }
    }
  }
  env_steps_ += in.envs;
}

int Qmix::greedy_action(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask) {
  const int k = cfg_.share_parameters ? 0 : agent;
  const int d = task_.obs_dim;
  in_.setZero(1, d + (cfg_.share_parameters ? task_.num_agents : 0));
  std::copy_n(obs.data(), d, in_.data());
  if (cfg_.share_parameters) in_(0, d + agent) = 1.0f;
  mask_ = Eigen::Map<const MaskMatrix>(mask.data(), 1, task_.num_actions);
  q_[static_cast<std::size_t>(k)].forward(in_, cache_);
  return argmax_masked<float>(cache_.out, mask_, 0);
}

void Qmix::add_episode(const Rollout& episode) {
  COSEARCH_ASSERT(episode.envs == 1 && episode.spec == task_, "Qmix: episode shape");
  replay_.add_episode(episode);
  ++episodes_;
}

int Qmix::train_due() {
  const std::int64_t due = env_steps_ / cfg_.update_every;
  if (replay_.transitions() < cfg_.learning_starts) {
    rounds_ = due;  // no catching up once the replay is ready
    return 0;
  }
  int steps = 0;
  for (; rounds_ < due; ++rounds_) {
    double sum = 0;
    for (int u = 0; u < cfg_.minibatches; ++u) sum += train_step();
    if (cfg_.minibatches > 0) last_loss_ = sum / cfg_.minibatches;
    steps += cfg_.minibatches;
  }
  update_targets_if_due();
  return steps;
}

namespace {

// The allowed action of highest value (the lowest index on ties), as argmax_masked.
int masked_argmax(const float* q, const std::uint8_t* mask, int actions) {
  int best = -1;
  for (int a = 0; a < actions; ++a) {
    if (mask[a] != 0 && (best < 0 || q[a] > q[best])) best = a;
  }
  COSEARCH_ASSERT(best >= 0, "Qmix: no allowed action");
  return best;
}

}  // namespace

double Qmix::train_step() {
  replay_.sample(cfg_.batch_size, update_rng_, ws_.batch);
  q_values();
  const double loss = td_gradient();
  apply_gradient();
  ++updates_;
  return loss;
}

// Network k's input for the sampled observations (next: after the action). Separate
// networks read the batch's rows of their agent; a shared network reads every agent's row
// with its one-hot id, rows [b][agent].
const MatrixF& Qmix::batch_input(std::size_t k, bool next) {
  const std::vector<MatrixF>& obs = next ? ws_.batch.next_obs : ws_.batch.obs;
  if (!cfg_.share_parameters) return obs[k];
  const int n = task_.num_agents;
  const int d = task_.obs_dim;
  const auto b = static_cast<int>(obs[0].rows());
  std::vector<MatrixF>& in = next ? ws_.next_in : ws_.in;
  in.resize(1);
  MatrixF& x = in[0];
  x.setZero(static_cast<Eigen::Index>(b) * n, d + n);
  for (int r = 0; r < b; ++r) {
    for (int i = 0; i < n; ++i) {
      const auto row = static_cast<Eigen::Index>(r) * n + i;
      x.row(row).head(d) = obs[static_cast<std::size_t>(i)].row(r);
      x(row, d + i) = 1.0f;
    }
  }
  return x;
}

// Q of the chosen actions, online (with the cache for backward), and the bootstrap values
// Q_target(o', a*) with a* the masked argmax of the online (double Q) or target network.
void Qmix::q_values() {
  const int n = task_.num_agents;
  const int na = task_.num_actions;
  const int b = cfg_.batch_size;
  const TransitionBatch& tb = ws_.batch;
  ws_.online.resize(q_.size());
  ws_.online_next.resize(q_.size());
  ws_.target_next.resize(q_.size());
  ws_.chosen.resize(b, n);
  ws_.target.resize(b, n);
  for (std::size_t k = 0; k < q_.size(); ++k) {
    q_[k].forward(batch_input(k, false), ws_.online[k]);
    const MatrixF& next_in = batch_input(k, true);
    q_target_[k].forward(next_in, ws_.target_next[k]);
    if (cfg_.double_q) q_[k].forward(next_in, ws_.online_next[k]);
    const MatrixF& pick = cfg_.double_q ? ws_.online_next[k].out : ws_.target_next[k].out;
    const int agents_here = cfg_.share_parameters ? n : 1;
    for (int t = 0; t < b; ++t) {
      for (int ii = 0; ii < agents_here; ++ii) {
        const int i = cfg_.share_parameters ? ii : static_cast<int>(k);
        const Eigen::Index row = cfg_.share_parameters ? Eigen::Index{t} * n + i : t;
        const std::size_t ti = static_cast<std::size_t>(t) * n + static_cast<std::size_t>(i);
        ws_.chosen(t, i) = ws_.online[k].out(row, tb.action[ti]);
        const int best = masked_argmax(pick.row(row).data(), tb.next_mask.data() + ti * na, na);
        ws_.target(t, i) = ws_.target_next[k].out(row, best);
      }
    }
  }
}

// The TD loss of the batch and its gradient dL/dQ_i(o, a) into ws_.dq (B, agents).
double Qmix::td_gradient() {
  const int n = task_.num_agents;
  const int b = cfg_.batch_size;
  const auto g = static_cast<float>(cfg_.gamma);
  const TransitionBatch& tb = ws_.batch;
  double loss = 0;
  if (cfg_.mixer) {
    // y = mean_i r_i + gamma (1 - terminated) Q_tot^target(s', q^target); L = mean (Q_tot - y)^2.
    mixer_target_.forward(ws_.target, tb.next_state, ws_.mix_target, ws_.qtot_target);
    mixer_.forward(ws_.chosen, tb.state, ws_.mix, ws_.qtot);
    ws_.dqtot.resize(b, 1);
    for (int t = 0; t < b; ++t) {
      const float y = tb.reward.row(t).mean() +
                      g * tb.not_done[static_cast<std::size_t>(t)] * ws_.qtot_target(t, 0);
      const float td = ws_.qtot(t, 0) - y;
      loss += static_cast<double>(td) * td;
      ws_.dqtot(t, 0) = 2.0f * td / static_cast<float>(b);
    }
    loss /= b;
    mixer_.backward(ws_.chosen, tb.state, ws_.mix, ws_.dqtot, ws_.dq);
  } else {
    // IQL: y_i = r_i + gamma (1 - terminated) Q_i^target(o', a*); L = mean_{t,i} (Q_i - y_i)^2.
    ws_.dq.resize(b, n);
    for (int t = 0; t < b; ++t) {
      for (int i = 0; i < n; ++i) {
        const float y =
            tb.reward(t, i) + g * tb.not_done[static_cast<std::size_t>(t)] * ws_.target(t, i);
        const float td = ws_.chosen(t, i) - y;
        loss += static_cast<double>(td) * td;
        ws_.dq(t, i) = 2.0f * td / static_cast<float>(b * n);
      }
    }
    loss /= static_cast<double>(b) * n;
  }
  return loss;
}

// Backward through each agent network from dL/dQ at the chosen actions, then one Adam step
// with the gradient norm clipped (folded into the step).
void Qmix::apply_gradient() {
  const int n = task_.num_agents;
  const int na = task_.num_actions;
  const int b = cfg_.batch_size;
  ws_.dout.resize(q_.size());
  for (std::size_t k = 0; k < q_.size(); ++k) {
    MatrixF& dout = ws_.dout[k];
    dout.setZero(ws_.online[k].out.rows(), na);
    const int agents_here = cfg_.share_parameters ? n : 1;
    for (int t = 0; t < b; ++t) {
      for (int ii = 0; ii < agents_here; ++ii) {
        const int i = cfg_.share_parameters ? ii : static_cast<int>(k);
        const Eigen::Index row = cfg_.share_parameters ? Eigen::Index{t} * n + i : t;
        dout(row,
             ws_.batch.action[static_cast<std::size_t>(t) * n + static_cast<std::size_t>(i)]) +=
            ws_.dq(t, i);
      }
    }
    q_[k].backward(batch_input(k, false), ws_.online[k], dout);
  }
  const double norm = grad_norm(params_);
  opt_.step(params_, clip_scale<float>(norm, cfg_.max_grad_norm));
}

// Hard copies of the online networks every target_update_steps environment steps.
void Qmix::update_targets_if_due() {
  if (env_steps_ - last_target_step_ < cfg_.target_update_steps) return;
  last_target_step_ = env_steps_;
  for (std::size_t k = 0; k < q_.size(); ++k) q_target_[k].copy_weights_from(q_[k]);
  if (cfg_.mixer) mixer_target_.copy_weights_from(mixer_);
}

namespace {

void write_params(CheckpointWriter& w, const ParamList<float>& ps) {
  w.i64(static_cast<std::int64_t>(ps.size()));
  for (const Param<float>* p : ps) w.matrix(p->value);
}

void read_params(CheckpointReader& r, const ParamList<float>& ps, const std::string& name) {
  r.expect_i64(static_cast<std::int64_t>(ps.size()), name + " parameter count");
  for (std::size_t i = 0; i < ps.size(); ++i) {
    r.matrix_into(ps[i]->value, name + " parameter " + std::to_string(i));
  }
}

ParamList<float> target_params(std::vector<Net<float>>& nets, Mixer<float>* mixer) {
  ParamList<float> out;
  for (auto& n : nets) {
    for (Param<float>* p : n.params()) out.push_back(p);
  }
  if (mixer != nullptr) {
    for (Param<float>* p : mixer->params()) out.push_back(p);
  }
  return out;
}

}  // namespace

void Qmix::save(CheckpointWriter& w) const {
  w.tag("qmix");
  for (int v :
       {task_.num_agents, task_.obs_dim, task_.state_dim, task_.num_actions, task_.obs_map.height,
        task_.obs_map.width, task_.obs_map.channels, task_.state_map.height, task_.state_map.width,
        task_.state_map.channels, task_.max_steps}) {
    w.i64(v);
  }
  w.i64(cfg_.mixer ? 1 : 0);
  w.i64(cfg_.share_parameters ? 1 : 0);
  w.ints(cfg_.agent.conv_channels);
  w.ints(cfg_.agent.hidden);
  w.i64(static_cast<std::int64_t>(cfg_.agent.activation));
  w.i64(cfg_.agent.layer_norm ? 1 : 0);
  for (int v : {cfg_.mixer_embed, cfg_.hypernet_embed, cfg_.buffer_steps, cfg_.batch_size,
                cfg_.update_every, cfg_.minibatches, cfg_.learning_starts, cfg_.target_update_steps,
                cfg_.epsilon_anneal_episodes}) {
    w.i64(v);
  }
  w.i64(cfg_.double_q ? 1 : 0);
  for (double v : {cfg_.lr, cfg_.adam_eps, cfg_.max_grad_norm, cfg_.gamma, cfg_.epsilon_start,
                   cfg_.epsilon_finish}) {
    w.f64(v);
  }
  w.tag("state");
  auto* self = const_cast<Qmix*>(this);
  write_params(w, self->params_);
  write_params(w, target_params(self->q_target_, cfg_.mixer ? &self->mixer_target_ : nullptr));
  w.i64(self->opt_.steps());
  for (const MatrixF& m : self->opt_.first_moments()) w.matrix(m);
  for (const MatrixF& m : self->opt_.second_moments()) w.matrix(m);
  w.i64(updates_);
  w.i64(env_steps_);
  w.i64(episodes_);
  w.i64(rounds_);
  w.i64(last_target_step_);
  w.rng(act_rng_);
  w.rng(update_rng_);
  w.tag("end");
}

void Qmix::read_header(CheckpointReader& r, TaskSpec& t, QmixConfig& c) {
  r.tag("qmix");
  for (int* v : {&t.num_agents, &t.obs_dim, &t.state_dim, &t.num_actions, &t.obs_map.height,
                 &t.obs_map.width, &t.obs_map.channels, &t.state_map.height, &t.state_map.width,
                 &t.state_map.channels, &t.max_steps}) {
    *v = static_cast<int>(r.i64());
  }
  c.mixer = r.i64() != 0;
  c.share_parameters = r.i64() != 0;
  c.agent.conv_channels = r.ints();
  c.agent.hidden = r.ints();
  c.agent.activation = static_cast<Activation>(r.i64());
  c.agent.layer_norm = r.i64() != 0;
  for (int* v :
       {&c.mixer_embed, &c.hypernet_embed, &c.buffer_steps, &c.batch_size, &c.update_every,
        &c.minibatches, &c.learning_starts, &c.target_update_steps, &c.epsilon_anneal_episodes}) {
    *v = static_cast<int>(r.i64());
  }
  c.double_q = r.i64() != 0;
  for (double* v :
       {&c.lr, &c.adam_eps, &c.max_grad_norm, &c.gamma, &c.epsilon_start, &c.epsilon_finish}) {
    *v = r.f64();
  }
}

void Qmix::load(CheckpointReader& r) {
  TaskSpec t;
  QmixConfig c;
  read_header(r, t, c);
  if (!(t == task_)) r.fail("task dimensions differ from this learner's");
  if (c.mixer != cfg_.mixer || c.share_parameters != cfg_.share_parameters ||
      !(c.agent == cfg_.agent) || c.mixer_embed != cfg_.mixer_embed ||
      c.hypernet_embed != cfg_.hypernet_embed) {
    r.fail("network layout (mixer, sharing or layer sizes) differs from this learner's");
  }
  cfg_ = c;
  r.tag("state");
  read_params(r, params_, "q");
  read_params(r, target_params(q_target_, cfg_.mixer ? &mixer_target_ : nullptr), "target");
  opt_.set_steps(r.i64());
  for (std::size_t i = 0; i < params_.size(); ++i) {
    r.matrix_into(opt_.first_moments()[i], "Adam m " + std::to_string(i));
  }
  for (std::size_t i = 0; i < params_.size(); ++i) {
    r.matrix_into(opt_.second_moments()[i], "Adam v " + std::to_string(i));
  }
  opt_.set_lr(cfg_.lr);
  updates_ = r.i64();
  env_steps_ = r.i64();
  episodes_ = r.i64();
  rounds_ = r.i64();
  last_target_step_ = r.i64();
  r.rng(act_rng_);
  r.rng(update_rng_);
  r.tag("end");
}

}  // namespace cosearch::learning
