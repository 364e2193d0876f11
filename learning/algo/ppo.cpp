#include "learning/algo/ppo.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "learning/algo/gae.h"
#include "learning/algo/ppo_loss.h"
#include "learning/assert.h"
#include "learning/error.h"
#include "learning/nn/categorical.h"

namespace cosearch::learning {

ConfigProblems validate(const PpoConfig& c) {
  ConfigProblems p;
  auto check = [&](bool ok, const char* key, double v, const char* what) {
    if (!ok) p.push_back({std::string("ppo.") + key, std::to_string(v), what});
  };
  check(c.actor_lr > 0, "actor_lr", c.actor_lr, "must be > 0");
  check(c.critic_lr > 0, "critic_lr", c.critic_lr, "must be > 0");
  check(c.adam_eps > 0, "adam_eps", c.adam_eps, "must be > 0");
  check(c.epochs >= 1, "epochs", c.epochs, "must be >= 1");
  check(c.minibatches >= 1, "minibatches", c.minibatches, "must be >= 1");
  check(c.clip > 0 && c.clip < 1, "clip", c.clip, "must be in (0, 1)");
  check(c.entropy_coef >= 0, "entropy_coef", c.entropy_coef, "must be >= 0");
  check(c.value_loss_coef > 0, "value_loss_coef", c.value_loss_coef, "must be > 0");
  check(c.max_grad_norm > 0, "max_grad_norm", c.max_grad_norm, "must be > 0");
  check(c.huber_delta >= 0, "huber_delta", c.huber_delta, "must be >= 0 (0: squared error)");
  check(c.gamma >= 0 && c.gamma <= 1, "gamma", c.gamma, "must be in [0, 1]");
  check(c.gae_lambda >= 0 && c.gae_lambda <= 1, "gae_lambda", c.gae_lambda, "must be in [0, 1]");
  return p;
}

namespace {

NetSpec make_spec(const NetShape& shape, int input_dim, MapShape map, int output_dim,
                  double gain) {
  return NetSpec{.input_dim = input_dim,
                 .map = shape.conv_channels.empty() ? MapShape{} : map,
                 .conv_channels = shape.conv_channels,
                 .hidden = shape.hidden,
                 .output_dim = output_dim,
                 .activation = shape.activation,
                 .layer_norm = shape.layer_norm,
                 .output_gain = gain};
}

}  // namespace

NetSpec Ppo::actor_spec(const TaskSpec& t, const PpoConfig& c) {
  const int extra = c.share_parameters ? t.num_agents : 0;
  return make_spec(c.actor, t.obs_dim + extra, t.obs_map, t.num_actions, 0.01);
}

NetSpec Ppo::critic_spec(const TaskSpec& t, const PpoConfig& c) {
  const int extra = c.share_parameters ? t.num_agents : 0;
  if (c.centralized_critic) return make_spec(c.critic, t.state_dim + extra, t.state_map, 1, 1.0);
  return make_spec(c.critic, t.obs_dim + extra, t.obs_map, 1, 1.0);
}

Ppo::Ppo(const TaskSpec& task, const PpoConfig& config, std::uint64_t seed)
    : task_{task},
      cfg_{config},
      act_rng_{derive_seed(seed, 1)},
      update_rng_{derive_seed(seed, 2)} {
  const ConfigProblems problems = validate(config);
  if (!problems.empty()) {
    throw Error(problems[0].key + " = " + problems[0].value + ": " + problems[0].what);
  }
  const int nets = config.share_parameters ? 1 : task.num_agents;
  Rng init_rng{derive_seed(seed, 0)};
  for (int k = 0; k < nets; ++k) {
    actors_.emplace_back(actor_spec(task, config));
    actors_.back().init(init_rng);
    critics_.emplace_back(critic_spec(task, config));
    critics_.back().init(init_rng);
  }
  for (int k = 0; k < nets; ++k) {
    actor_opt_.emplace_back(actors_[static_cast<std::size_t>(k)].params(),
                            AdamConfig{.lr = config.actor_lr, .eps = config.adam_eps});
    critic_opt_.emplace_back(critics_[static_cast<std::size_t>(k)].params(),
                             AdamConfig{.lr = config.critic_lr, .eps = config.adam_eps});
    value_norm_.emplace_back();
  }
}

std::size_t Ppo::samples_per_row() const {
  return cfg_.share_parameters ? static_cast<std::size_t>(task_.num_agents) : 1;
}

std::size_t Ppo::sample_index(int k, std::size_t j) const {
  return cfg_.share_parameters ? j : j * static_cast<std::size_t>(task_.num_agents) + k;
}

void Ppo::actor_input(int k, const float* obs, int rows, MatrixF& out) const {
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
      const std::size_t row = static_cast<std::size_t>(r) * n + i;
      std::copy_n(obs + row * d, d, out.row(static_cast<Eigen::Index>(row)).data());
      out(static_cast<Eigen::Index>(row), d + i) = 1.0f;
    }
  }
}

void Ppo::critic_input(int k, const float* obs, const float* state, int rows,
                       MatrixF& out) const {
  if (!cfg_.centralized_critic) {
    actor_input(k, obs, rows, out);
    return;
  }
  const int n = task_.num_agents;
  const int d = task_.state_dim;
  if (!cfg_.share_parameters) {
    out.resize(rows, d);
    for (int r = 0; r < rows; ++r) {
      std::copy_n(state + static_cast<std::size_t>(r) * d, d, out.row(r).data());
    }
    return;
  }
  out.setZero(static_cast<Eigen::Index>(rows) * n, d + n);
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < n; ++i) {
      const auto row = static_cast<Eigen::Index>(r) * n + i;
      std::copy_n(state + static_cast<std::size_t>(r) * d, d, out.row(row).data());
      out(row, d + i) = 1.0f;
    }
  }
}

void Ppo::mask_input(int k, const std::uint8_t* mask, int rows, MaskMatrix& out) const {
  const int n = task_.num_agents;
  const int a = task_.num_actions;
  if (cfg_.share_parameters) {
    out = Eigen::Map<const MaskMatrix>(mask, static_cast<Eigen::Index>(rows) * n, a);
    return;
  }
  out.resize(rows, a);
  for (int r = 0; r < rows; ++r) {
    std::copy_n(mask + (static_cast<std::size_t>(r) * n + k) * a, a, out.row(r).data());
  }
}

void Ppo::act(const StepBatch& in, std::span<std::int32_t> actions, std::span<float> log_probs,
              std::span<float> values_out) {
  for (int k = 0; k < num_networks(); ++k) {
    actor_input(k, in.obs.data(), in.envs, in_);
    mask_input(k, in.mask.data(), in.envs, mask_);
    actors_[static_cast<std::size_t>(k)].forward(in_, cache_);
    masked_log_softmax<float>(cache_.out, mask_, logp_);
    for (Eigen::Index j = 0; j < logp_.rows(); ++j) {
      const std::size_t s = sample_index(k, static_cast<std::size_t>(j));
      const int a = sample_masked<float>(logp_, mask_, j, act_rng_);
      actions[s] = a;
      log_probs[s] = logp_(j, a);
    }
  }
  values(in, values_out);
}

void Ppo::act_greedy(const StepBatch& in, std::span<std::int32_t> actions) {
  for (int k = 0; k < num_networks(); ++k) {
    actor_input(k, in.obs.data(), in.envs, in_);
    mask_input(k, in.mask.data(), in.envs, mask_);
    actors_[static_cast<std::size_t>(k)].forward(in_, cache_);
    for (Eigen::Index j = 0; j < cache_.out.rows(); ++j) {
      actions[sample_index(k, static_cast<std::size_t>(j))] =
          argmax_masked<float>(cache_.out, mask_, j);
    }
  }
}

int Ppo::greedy_action(int agent, std::span<const float> obs,
                       std::span<const std::uint8_t> mask) {
  const int k = cfg_.share_parameters ? 0 : agent;
  const int d = task_.obs_dim;
  in_.setZero(1, d + (cfg_.share_parameters ? task_.num_agents : 0));
  std::copy_n(obs.data(), d, in_.data());
  if (cfg_.share_parameters) in_(0, d + agent) = 1.0f;
  mask_ = Eigen::Map<const MaskMatrix>(mask.data(), 1, task_.num_actions);
  actors_[static_cast<std::size_t>(k)].forward(in_, cache_);
  return argmax_masked<float>(cache_.out, mask_, 0);
}

void Ppo::values(const StepBatch& in, std::span<float> out) {
  for (int k = 0; k < num_networks(); ++k) {
    critic_input(k, in.obs.data(), in.state.data(), in.envs, cin_);
    critics_[static_cast<std::size_t>(k)].forward(cin_, ccache_);
    for (Eigen::Index j = 0; j < ccache_.out.rows(); ++j) {
      out[sample_index(k, static_cast<std::size_t>(j))] = ccache_.out(j, 0);
    }
  }
}

PpoStats Ppo::update(const Rollout& r) {
  COSEARCH_LEARNING_ASSERT(r.spec == task_, "Ppo::update: rollout of another task");
  const int n = task_.num_agents;
  const int rows = r.steps * r.envs;
  const std::size_t total = static_cast<std::size_t>(rows) * n;

  // GAE per (env, agent) in the reward scale: values denormalised by that agent's network.
  std::vector<float> adv(total), ret(total);
  {
    const auto steps = static_cast<std::size_t>(r.steps);
    std::vector<float> rw(steps), v(steps), nv(steps), a(steps), g(steps);
    std::vector<std::uint8_t> te(steps), tr(steps);
    for (int e = 0; e < r.envs; ++e) {
      for (int i = 0; i < n; ++i) {
        const ValueNorm& vn = value_norm_[cfg_.share_parameters ? 0 : static_cast<std::size_t>(i)];
        for (int t = 0; t < r.steps; ++t) {
          const std::size_t s = r.agent_index(t, e, i);
          const auto ts = static_cast<std::size_t>(t);
          rw[ts] = r.reward[s];
          v[ts] = cfg_.value_norm ? static_cast<float>(vn.denormalize(r.value[s])) : r.value[s];
          nv[ts] = cfg_.value_norm ? static_cast<float>(vn.denormalize(r.next_value[s]))
                                   : r.next_value[s];
          te[ts] = r.terminated[r.env_index(t, e)];
          tr[ts] = r.truncated[r.env_index(t, e)];
        }
        compute_gae(rw, v, nv, te, tr, cfg_.gamma, cfg_.gae_lambda, a, g);
        for (int t = 0; t < r.steps; ++t) {
          adv[r.agent_index(t, e, i)] = a[static_cast<std::size_t>(t)];
          ret[r.agent_index(t, e, i)] = g[static_cast<std::size_t>(t)];
        }
      }
    }
  }

  PpoStats stats;
  int count = 0;
  const double clip = cfg_.clip;
  MatrixF x, cx, xb, cxb, dlogits, dv;
  MaskMatrix m, mb;
  Net<float>::Cache ac, cc;
  for (int k = 0; k < num_networks(); ++k) {
    auto& actor = actors_[static_cast<std::size_t>(k)];
    auto& critic = critics_[static_cast<std::size_t>(k)];
    auto& vn = value_norm_[static_cast<std::size_t>(k)];
    const ParamList<float> ap = actor.params();
    const ParamList<float> cp = critic.params();
    actor_input(k, r.obs.data(), rows, x);
    critic_input(k, r.obs.data(), r.state.data(), rows, cx);
    mask_input(k, r.mask.data(), rows, m);
    const auto samples = static_cast<Eigen::Index>(x.rows());
    Eigen::VectorXi act(samples);
    Eigen::VectorXf old_logp(samples), old_v(samples), a(samples), g(samples);
    for (Eigen::Index j = 0; j < samples; ++j) {
      const std::size_t s = sample_index(k, static_cast<std::size_t>(j));
      act(j) = r.action[s];
      old_logp(j) = r.log_prob[s];
      old_v(j) = r.value[s];
      a(j) = adv[s];
      g(j) = ret[s];
    }
    if (cfg_.normalize_advantages && samples > 1) {
      // Official MAPPO: (A - mean) / (std + 1e-5), population std over the whole batch.
      const double mean = a.cast<double>().mean();
      const double var = (a.cast<double>().array() - mean).square().mean();
      a = ((a.cast<double>().array() - mean) / (std::sqrt(var) + 1e-5)).cast<float>();
    }
    std::vector<Eigen::Index> perm(static_cast<std::size_t>(samples));
    std::iota(perm.begin(), perm.end(), Eigen::Index{0});
    const Eigen::Index mbsize = (samples + cfg_.minibatches - 1) / cfg_.minibatches;
    for (int epoch = 0; epoch < cfg_.epochs; ++epoch) {
      if (cfg_.minibatches > 1) {
        for (std::size_t j = perm.size(); j > 1; --j) {
          std::swap(perm[j - 1], perm[update_rng_.uniform_int(j)]);
        }
      }
      for (int mbi = 0; mbi < cfg_.minibatches; ++mbi) {
        const Eigen::Index lo = mbi * mbsize;
        const Eigen::Index hi = std::min(samples, lo + mbsize);
        if (hi <= lo) continue;
        const Eigen::Index bsz = hi - lo;
        const bool whole = cfg_.minibatches == 1;
        std::vector<Eigen::Index> idx(perm.begin() + lo, perm.begin() + hi);
        if (!whole) {
          xb = x(idx, Eigen::all);
          cxb = cx(idx, Eigen::all);
          mb = m(idx, Eigen::all);
        }
        const MatrixF& X = whole ? x : xb;
        const MatrixF& CX = whole ? cx : cxb;
        const MaskMatrix& M = whole ? m : mb;

        // Actor: L = -mean(min(rho A, clip(rho) A)) - c_ent mean(H).
        actor.forward(X, ac);
        masked_log_softmax<float>(ac.out, M, logp_);
        Eigen::VectorXf c_logp(bsz), c_ent = Eigen::VectorXf::Constant(
                                                bsz, static_cast<float>(-cfg_.entropy_coef / static_cast<double>(bsz)));
        Eigen::VectorXi ab(bsz);
        double pl = 0, ent = 0, kl = 0, clipped = 0;
        for (Eigen::Index j = 0; j < bsz; ++j) {
          const Eigen::Index s = idx[static_cast<std::size_t>(j)];
          ab(j) = act(s);
          const double lp = logp_(j, act(s));
          const double rho = std::exp(lp - static_cast<double>(old_logp(s)));
          double dlp = 0;
          pl += clipped_surrogate_loss(lp, old_logp(s), a(s), clip, &dlp);
          c_logp(j) = static_cast<float>(dlp / static_cast<double>(bsz));
          kl += static_cast<double>(old_logp(s)) - lp;
          clipped += std::abs(rho - 1) > clip ? 1 : 0;
          double h = 0;
          for (Eigen::Index q = 0; q < logp_.cols(); ++q) {
            if (M(j, q) != 0) h -= std::exp(static_cast<double>(logp_(j, q))) * logp_(j, q);
          }
          ent += h;
        }
        masked_categorical_backward<float>(logp_, M, ab, c_logp, c_ent, dlogits);
        actor.backward(X, ac, dlogits);
        stats.actor_grad_norm += clip_grad_norm(ap, cfg_.max_grad_norm);
        actor_opt_[static_cast<std::size_t>(k)].step(ap);

        // Critic: L = c_v mean(max(huber(R - V), huber(R - V_clipped))) in normalised units.
        critic.forward(CX, cc);
        if (cfg_.value_norm) {
          std::vector<float> gb(static_cast<std::size_t>(bsz));
          for (Eigen::Index j = 0; j < bsz; ++j) gb[static_cast<std::size_t>(j)] = g(idx[static_cast<std::size_t>(j)]);
          vn.update(gb);
        }
        dv.resize(bsz, 1);
        double vl = 0;
        for (Eigen::Index j = 0; j < bsz; ++j) {
          const Eigen::Index s = idx[static_cast<std::size_t>(j)];
          const double target = cfg_.value_norm ? vn.normalize(g(s)) : g(s);
          double grad = 0;
          vl += clipped_value_loss(cc.out(j, 0), old_v(s), target, clip, cfg_.huber_delta,
                                   cfg_.clip_value_loss, &grad);
          dv(j, 0) = static_cast<float>(cfg_.value_loss_coef * grad / static_cast<double>(bsz));
        }
        critic.backward(CX, cc, dv);
        stats.critic_grad_norm += clip_grad_norm(cp, cfg_.max_grad_norm);
        critic_opt_[static_cast<std::size_t>(k)].step(cp);

        stats.policy_loss += pl / static_cast<double>(bsz);
        stats.value_loss += vl / static_cast<double>(bsz);
        stats.entropy += ent / static_cast<double>(bsz);
        stats.approx_kl += kl / static_cast<double>(bsz);
        stats.clip_fraction += clipped / static_cast<double>(bsz);
        ++count;
      }
    }
  }
  if (count > 0) {
    const double c = count;
    stats.policy_loss /= c;
    stats.value_loss /= c;
    stats.entropy /= c;
    stats.approx_kl /= c;
    stats.clip_fraction /= c;
    stats.actor_grad_norm /= c;
    stats.critic_grad_norm /= c;
  }
  ++updates_;
  return stats;
}

namespace {

void write_shape(CheckpointWriter& w, const NetShape& s) {
  w.ints(s.conv_channels);
  w.ints(s.hidden);
  w.i64(static_cast<std::int64_t>(s.activation));
  w.i64(s.layer_norm ? 1 : 0);
}

NetShape read_shape(CheckpointReader& r) {
  NetShape s;
  s.conv_channels = r.ints();
  s.hidden = r.ints();
  s.activation = static_cast<Activation>(r.i64());
  s.layer_norm = r.i64() != 0;
  return s;
}

void write_task(CheckpointWriter& w, const TaskSpec& t) {
  for (int v : {t.num_agents, t.obs_dim, t.state_dim, t.num_actions, t.obs_map.height,
                t.obs_map.width, t.obs_map.channels, t.state_map.height, t.state_map.width,
                t.state_map.channels, t.max_steps}) {
    w.i64(v);
  }
}

TaskSpec read_task(CheckpointReader& r) {
  TaskSpec t;
  for (int* v : {&t.num_agents, &t.obs_dim, &t.state_dim, &t.num_actions, &t.obs_map.height,
                 &t.obs_map.width, &t.obs_map.channels, &t.state_map.height,
                 &t.state_map.width, &t.state_map.channels, &t.max_steps}) {
    *v = static_cast<int>(r.i64());
  }
  return t;
}

std::string describe(const TaskSpec& t) {
  return std::to_string(t.num_agents) + " agents, obs " + std::to_string(t.obs_dim) +
         ", state " + std::to_string(t.state_dim) + ", actions " +
         std::to_string(t.num_actions);
}

void write_net(CheckpointWriter& w, Net<float>& net, Adam<float>& opt) {
  const ParamList<float> ps = net.params();
  w.i64(static_cast<std::int64_t>(ps.size()));
  for (Param<float>* p : ps) w.matrix(p->value);
  w.i64(opt.steps());
  for (const MatrixF& m : opt.first_moments()) w.matrix(m);
  for (const MatrixF& m : opt.second_moments()) w.matrix(m);
}

void read_net(CheckpointReader& r, Net<float>& net, Adam<float>& opt, const std::string& name) {
  const ParamList<float> ps = net.params();
  r.expect_i64(static_cast<std::int64_t>(ps.size()), name + " parameter count");
  for (std::size_t i = 0; i < ps.size(); ++i) {
    r.matrix_into(ps[i]->value, name + " parameter " + std::to_string(i));
  }
  opt.set_steps(r.i64());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    r.matrix_into(opt.first_moments()[i], name + " Adam m " + std::to_string(i));
  }
  for (std::size_t i = 0; i < ps.size(); ++i) {
    r.matrix_into(opt.second_moments()[i], name + " Adam v " + std::to_string(i));
  }
}

}  // namespace

void Ppo::save(CheckpointWriter& w) const {
  w.tag("ppo");
  write_task(w, task_);
  w.i64(cfg_.centralized_critic ? 1 : 0);
  w.i64(cfg_.share_parameters ? 1 : 0);
  write_shape(w, cfg_.actor);
  write_shape(w, cfg_.critic);
  for (double v : {cfg_.actor_lr, cfg_.critic_lr, cfg_.adam_eps, cfg_.clip, cfg_.entropy_coef,
                   cfg_.value_loss_coef, cfg_.max_grad_norm, cfg_.huber_delta, cfg_.gamma,
                   cfg_.gae_lambda}) {
    w.f64(v);
  }
  w.i64(cfg_.epochs);
  w.i64(cfg_.minibatches);
  w.i64((cfg_.clip_value_loss ? 1 : 0) | (cfg_.value_norm ? 2 : 0) |
        (cfg_.normalize_advantages ? 4 : 0));
  w.tag("state");
  auto* self = const_cast<Ppo*>(this);
  for (std::size_t k = 0; k < actors_.size(); ++k) {
    write_net(w, self->actors_[k], self->actor_opt_[k]);
    write_net(w, self->critics_[k], self->critic_opt_[k]);
    const ValueNorm::State s = value_norm_[k].state();
    w.f64(s.mean);
    w.f64(s.mean_sq);
    w.f64(s.debias);
  }
  w.i64(updates_);
  w.rng(act_rng_);
  w.rng(update_rng_);
  w.tag("end");
}

void Ppo::read_header(CheckpointReader& r, TaskSpec& task, PpoConfig& cfg) {
  r.tag("ppo");
  task = read_task(r);
  cfg.centralized_critic = r.i64() != 0;
  cfg.share_parameters = r.i64() != 0;
  cfg.actor = read_shape(r);
  cfg.critic = read_shape(r);
  for (double* v : {&cfg.actor_lr, &cfg.critic_lr, &cfg.adam_eps, &cfg.clip, &cfg.entropy_coef,
                    &cfg.value_loss_coef, &cfg.max_grad_norm, &cfg.huber_delta, &cfg.gamma,
                    &cfg.gae_lambda}) {
    *v = r.f64();
  }
  cfg.epochs = static_cast<int>(r.i64());
  cfg.minibatches = static_cast<int>(r.i64());
  const std::int64_t flags = r.i64();
  cfg.clip_value_loss = (flags & 1) != 0;
  cfg.value_norm = (flags & 2) != 0;
  cfg.normalize_advantages = (flags & 4) != 0;
}

void Ppo::load(CheckpointReader& r) {
  TaskSpec task;
  PpoConfig cfg;
  read_header(r, task, cfg);
  if (!(task == task_)) {
    r.fail("task is (" + describe(task) + "), this learner's is (" + describe(task_) + ")");
  }
  if (cfg.share_parameters != cfg_.share_parameters ||
      cfg.centralized_critic != cfg_.centralized_critic || !(cfg.actor == cfg_.actor) ||
      !(cfg.critic == cfg_.critic)) {
    r.fail("network layout (sharing, critic input or layer sizes) differs from this learner's");
  }
  cfg_ = cfg;  // the hyperparameters continue as saved
  r.tag("state");
  for (std::size_t k = 0; k < actors_.size(); ++k) {
    read_net(r, actors_[k], actor_opt_[k], "actor/" + std::to_string(k));
    read_net(r, critics_[k], critic_opt_[k], "critic/" + std::to_string(k));
    ValueNorm::State s;
    s.mean = r.f64();
    s.mean_sq = r.f64();
    s.debias = r.f64();
    value_norm_[k].set_state(s);
    actor_opt_[k].set_lr(cfg_.actor_lr);
    critic_opt_[k].set_lr(cfg_.critic_lr);
  }
  updates_ = r.i64();
  r.rng(act_rng_);
  r.rng(update_rng_);
  r.tag("end");
}

}  // namespace cosearch::learning
