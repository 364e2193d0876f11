#include "learning/algo/qmix.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "learning/assert.h"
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
  check(c.max_grad_norm > 0, "max_grad_norm", c.max_grad_norm, "must be > 0");
  check(c.gamma >= 0 && c.gamma <= 1, "gamma", c.gamma, "must be in [0, 1]");
  check(c.target_update_interval >= 1, "target_update_interval", c.target_update_interval,
        "must be >= 1");
  check(c.buffer_episodes >= 1, "buffer_episodes", c.buffer_episodes, "must be >= 1");
  check(c.batch_episodes >= 1 && c.batch_episodes <= c.buffer_episodes, "batch_episodes",
        c.batch_episodes, "must be in [1, buffer_episodes]");
  check(c.epsilon_start >= 0 && c.epsilon_start <= 1, "epsilon_start", c.epsilon_start,
        "must be in [0, 1]");
  check(c.epsilon_finish >= 0 && c.epsilon_finish <= 1, "epsilon_finish", c.epsilon_finish,
        "must be in [0, 1]");
  check(c.epsilon_anneal_steps >= 0, "epsilon_anneal_steps", c.epsilon_anneal_steps,
        "must be >= 0");
  check(c.updates_per_episode >= 0, "updates_per_episode", c.updates_per_episode,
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
    : task_{task}, cfg_{config}, act_rng_{derive_seed(seed, 11)}, update_rng_{derive_seed(seed, 12)} {
  const ConfigProblems problems = validate(config);
  if (!problems.empty()) {
    throw Error(problems[0].key + " = " + problems[0].value + ": " + problems[0].what);
  }
  Rng init_rng{derive_seed(seed, 10)};
  const int nets = config.share_parameters ? 1 : task.num_agents;
  for (int k = 0; k < nets; ++k) {
    q_.emplace_back(agent_spec());
    q_.back().init(init_rng);
    q_target_.emplace_back(agent_spec());
    q_target_.back().copy_weights_from(q_.back());
  }
  if (config.mixer) {
    mixer_ = Mixer<float>(task.num_agents, task.state_dim, config.mixer_embed,
                          config.hypernet_embed);
    mixer_.init(init_rng);
    mixer_target_ = Mixer<float>(task.num_agents, task.state_dim, config.mixer_embed,
                                 config.hypernet_embed);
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
  if (cfg_.epsilon_anneal_steps == 0) return cfg_.epsilon_finish;
  const double f = std::min(1.0, static_cast<double>(env_steps_) / cfg_.epsilon_anneal_steps);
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
      const std::size_t s = cfg_.share_parameters ? static_cast<std::size_t>(j)
                                                  : static_cast<std::size_t>(j) * n + k;
      const std::uint8_t* m = in.mask.data() + s * na;
      if (act_rng_.uniform() < eps) {
        int allowed = 0;
        for (int a = 0; a < na; ++a) allowed += m[a] != 0 ? 1 : 0;
        COSEARCH_LEARNING_ASSERT(allowed > 0, "Qmix::act: no allowed action");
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

int Qmix::greedy_action(int agent, std::span<const float> obs,
                        std::span<const std::uint8_t> mask) {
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
  COSEARCH_LEARNING_ASSERT(episode.envs == 1 && episode.spec == task_, "Qmix: episode shape");
  if (buffer_.size() < static_cast<std::size_t>(cfg_.buffer_episodes)) {
    buffer_.push_back(episode);
  } else {
    buffer_[next_slot_] = episode;
  }
  next_slot_ = (next_slot_ + 1) % static_cast<std::size_t>(cfg_.buffer_episodes);
}

double Qmix::train_step() {
  COSEARCH_LEARNING_ASSERT(buffer_.size() >= static_cast<std::size_t>(cfg_.batch_episodes),
                           "Qmix::train_step: too few episodes buffered");
  const int n = task_.num_agents;
  const int na = task_.num_actions;
  const int d = task_.obs_dim;
  const int sd = task_.state_dim;
  // Sample batch_episodes distinct episodes (partial Fisher-Yates).
  std::vector<std::size_t> pool(buffer_.size());
  for (std::size_t j = 0; j < pool.size(); ++j) pool[j] = j;
  const auto batch = static_cast<std::size_t>(cfg_.batch_episodes);
  for (std::size_t j = 0; j < batch; ++j) {
    std::swap(pool[j], pool[j + update_rng_.uniform_int(pool.size() - j)]);
  }
  // All inputs t = 0..T of every episode ("rows"), and the transitions t < T.
  int rows = 0;
  int trans = 0;
  for (std::size_t j = 0; j < batch; ++j) {
    rows += buffer_[pool[j]].steps + 1;
    trans += buffer_[pool[j]].steps;
  }
  std::vector<float> obs(static_cast<std::size_t>(rows) * n * d);
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(rows) * n * na);
  MatrixF state(trans, sd), next_state(trans, sd);
  Eigen::VectorXi action(trans * n), cur_row(trans);
  MatrixF reward(trans, n);
  Eigen::VectorXf not_done(trans);
  {
    int row = 0;
    int tr = 0;
    for (std::size_t j = 0; j < batch; ++j) {
      const Rollout& e = buffer_[pool[j]];
      const std::size_t nd = static_cast<std::size_t>(n) * d;
      const std::size_t nm = static_cast<std::size_t>(n) * na;
      for (int t = 0; t <= e.steps; ++t, ++row) {
        const auto r = static_cast<std::size_t>(row);
        if (t < e.steps) {
          std::copy_n(e.obs.data() + static_cast<std::size_t>(t) * nd, nd, obs.data() + r * nd);
          std::copy_n(e.mask.data() + static_cast<std::size_t>(t) * nm, nm, mask.data() + r * nm);
        } else {
          std::copy_n(e.last_obs.data(), nd, obs.data() + r * nd);
          std::copy_n(e.last_mask.data(), nm, mask.data() + r * nm);
        }
      }
      for (int t = 0; t < e.steps; ++t, ++tr) {
        cur_row(tr) = row - (e.steps + 1) + t;
        const auto ts = static_cast<std::size_t>(t);
        state.row(tr) = Eigen::Map<const Eigen::RowVectorXf>(e.state.data() + ts * sd, sd);
        const float* ns = t + 1 < e.steps ? e.state.data() + (ts + 1) * sd : e.last_state.data();
        next_state.row(tr) = Eigen::Map<const Eigen::RowVectorXf>(ns, sd);
        for (int i = 0; i < n; ++i) {
          action(tr * n + i) = e.action[e.agent_index(t, 0, i)];
          reward(tr, i) = e.reward[e.agent_index(t, 0, i)];
        }
        not_done(tr) = e.terminated[ts] != 0 ? 0.0f : 1.0f;
      }
    }
  }
  // Q values of every row, online and target; chosen and target values per transition.
  std::vector<Net<float>::Cache> online(q_.size());
  std::vector<MatrixF> inputs(q_.size());
  MatrixF chosen(trans, n), target(trans, n);
  Net<float>::Cache tcache;
  MaskMatrix m1(1, na);
  for (std::size_t k = 0; k < q_.size(); ++k) {
    agent_input(static_cast<int>(k), obs.data(), rows, inputs[k]);
    q_[k].forward(inputs[k], online[k]);
    q_target_[k].forward(inputs[k], tcache);
    const int agents_here = cfg_.share_parameters ? n : 1;
    for (int tr = 0; tr < trans; ++tr) {
      for (int ii = 0; ii < agents_here; ++ii) {
        const int i = cfg_.share_parameters ? ii : static_cast<int>(k);
        const Eigen::Index row = cfg_.share_parameters ? Eigen::Index{cur_row(tr)} * n + i : cur_row(tr);
        const Eigen::Index next = cfg_.share_parameters ? row + n : row + 1;
        chosen(tr, i) = online[k].out(row, action(tr * n + i));
        const std::size_t mrow = static_cast<std::size_t>(cur_row(tr) + 1) * n + i;
        m1 = Eigen::Map<const MaskMatrix>(mask.data() + mrow * na, 1, na);
        const int best = cfg_.double_q ? argmax_masked<float>(online[k].out.row(next), m1, 0)
                                       : argmax_masked<float>(tcache.out.row(next), m1, 0);
        target(tr, i) = tcache.out(next, best);
      }
    }
  }
  const auto g = static_cast<float>(cfg_.gamma);
  MatrixF dq(trans, n);
  double loss = 0;
  if (cfg_.mixer) {
    // y = mean_i r_i + gamma (1 - terminated) Q_tot^target(s', q^target); L = mean (Q_tot - y)^2.
    Mixer<float>::Cache mc, tc;
    MatrixF qtot, qtot_t, dqtot(trans, 1);
    mixer_target_.forward(target, next_state, tc, qtot_t);
    mixer_.forward(chosen, state, mc, qtot);
    for (int tr = 0; tr < trans; ++tr) {
      const float y = reward.row(tr).mean() + g * not_done(tr) * qtot_t(tr, 0);
      const float td = qtot(tr, 0) - y;
      loss += static_cast<double>(td) * td;
      dqtot(tr, 0) = 2.0f * td / static_cast<float>(trans);
    }
    loss /= trans;
    mixer_.backward(chosen, state, mc, dqtot, dq);
  } else {
    // IQL: y_i = r_i + gamma (1 - terminated) Q_i^target(o', a*); L = mean_{t,i} (Q_i - y_i)^2.
    for (int tr = 0; tr < trans; ++tr) {
      for (int i = 0; i < n; ++i) {
        const float y = reward(tr, i) + g * not_done(tr) * target(tr, i);
        const float td = chosen(tr, i) - y;
        loss += static_cast<double>(td) * td;
        dq(tr, i) = 2.0f * td / static_cast<float>(trans * n);
      }
    }
    loss /= static_cast<double>(trans) * n;
  }
  for (std::size_t k = 0; k < q_.size(); ++k) {
    MatrixF dout = MatrixF::Zero(online[k].out.rows(), na);
    const int agents_here = cfg_.share_parameters ? n : 1;
    for (int tr = 0; tr < trans; ++tr) {
      for (int ii = 0; ii < agents_here; ++ii) {
        const int i = cfg_.share_parameters ? ii : static_cast<int>(k);
        const Eigen::Index row = cfg_.share_parameters ? Eigen::Index{cur_row(tr)} * n + i : cur_row(tr);
        dout(row, action(tr * n + i)) += dq(tr, i);
      }
    }
    q_[k].backward(inputs[k], online[k], dout);
  }
  clip_grad_norm(params_, cfg_.max_grad_norm);
  opt_.step(params_);
  ++updates_;
  if (updates_ % cfg_.target_update_interval == 0) {
    for (std::size_t k = 0; k < q_.size(); ++k) q_target_[k].copy_weights_from(q_[k]);
    if (cfg_.mixer) mixer_target_.copy_weights_from(mixer_);
  }
  return loss;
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
  for (int v : {task_.num_agents, task_.obs_dim, task_.state_dim, task_.num_actions,
                task_.obs_map.height, task_.obs_map.width, task_.obs_map.channels,
                task_.state_map.height, task_.state_map.width, task_.state_map.channels,
                task_.max_steps}) {
    w.i64(v);
  }
  w.i64(cfg_.mixer ? 1 : 0);
  w.i64(cfg_.share_parameters ? 1 : 0);
  w.ints(cfg_.agent.conv_channels);
  w.ints(cfg_.agent.hidden);
  w.i64(static_cast<std::int64_t>(cfg_.agent.activation));
  w.i64(cfg_.agent.layer_norm ? 1 : 0);
  for (int v : {cfg_.mixer_embed, cfg_.hypernet_embed, cfg_.target_update_interval,
                cfg_.buffer_episodes, cfg_.batch_episodes, cfg_.epsilon_anneal_steps,
                cfg_.updates_per_episode}) {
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
  w.rng(act_rng_);
  w.rng(update_rng_);
  w.tag("end");
}

void Qmix::read_header(CheckpointReader& r, TaskSpec& t, QmixConfig& c) {
  r.tag("qmix");
  for (int* v : {&t.num_agents, &t.obs_dim, &t.state_dim, &t.num_actions, &t.obs_map.height,
                 &t.obs_map.width, &t.obs_map.channels, &t.state_map.height,
                 &t.state_map.width, &t.state_map.channels, &t.max_steps}) {
    *v = static_cast<int>(r.i64());
  }
  c.mixer = r.i64() != 0;
  c.share_parameters = r.i64() != 0;
  c.agent.conv_channels = r.ints();
  c.agent.hidden = r.ints();
  c.agent.activation = static_cast<Activation>(r.i64());
  c.agent.layer_norm = r.i64() != 0;
  for (int* v : {&c.mixer_embed, &c.hypernet_embed, &c.target_update_interval,
                 &c.buffer_episodes, &c.batch_episodes, &c.epsilon_anneal_steps,
                 &c.updates_per_episode}) {
    *v = static_cast<int>(r.i64());
  }
  c.double_q = r.i64() != 0;
  for (double* v : {&c.lr, &c.adam_eps, &c.max_grad_norm, &c.gamma, &c.epsilon_start,
                    &c.epsilon_finish}) {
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
  r.rng(act_rng_);
  r.rng(update_rng_);
  r.tag("end");
}

}  // namespace cosearch::learning
