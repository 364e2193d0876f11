#include "learning/algo/ppo.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <omp.h>
#include <string>

#include "core/assert.h"
#include "learning/algo/gae.h"
#include "learning/algo/ppo_loss.h"
#include "learning/error.h"
#include "learning/nn/categorical.h"
#include "learning/parallel.h"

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
      act_rng_{stream_seed(seed, "ppo.act")},
      update_rng_{stream_seed(seed, "ppo.update")} {
  const ConfigProblems problems = validate(config);
  if (!problems.empty()) {
    throw Error(problems[0].key + " = " + problems[0].value + ": " + problems[0].what);
  }
  const int nets = config.share_parameters ? 1 : task.num_agents;
  Rng init_rng{stream_seed(seed, "ppo.init")};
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

namespace {
// Below this many multiply-adds per forward pass, a thread fork costs more than it saves.
constexpr std::int64_t kParallelMacs = 1 << 20;
}  // namespace

void Ppo::forward_all(const StepBatch& in, bool with_actors, bool with_critics) {
  const int nets = num_networks();
  ain_.resize(static_cast<std::size_t>(nets));
  cin_.resize(static_cast<std::size_t>(nets));
  acache_.resize(static_cast<std::size_t>(nets));
  ccache_.resize(static_cast<std::size_t>(nets));
  const int threads = num_threads();
  const bool par = threads > 1 && nets > 1 &&
                   critics_[0].forward_macs() * in.envs * static_cast<std::int64_t>(samples_per_row()) >= kParallelMacs;
  // Tasks: (actor k, critic k) pairs, or only one side.
  const int per = (with_actors ? 1 : 0) + (with_critics ? 1 : 0);
  const int tasks = per * nets;
#pragma omp parallel for num_threads(threads) schedule(static) if (par)
  for (int task = 0; task < tasks; ++task) {
    const int k = task / per;
    const auto uk = static_cast<std::size_t>(k);
    if (with_actors && (!with_critics || task % 2 == 0)) {
      actor_input(k, in.obs.data(), in.envs, ain_[uk]);
      actors_[uk].forward(ain_[uk], acache_[uk]);
    } else {
      critic_input(k, in.obs.data(), in.state.data(), in.envs, cin_[uk]);
      critics_[uk].forward(cin_[uk], ccache_[uk]);
    }
  }
}

void Ppo::act(const StepBatch& in, std::span<std::int32_t> actions, std::span<float> log_probs,
              std::span<float> values_out) {
  const bool with_values = !values_out.empty();
  forward_all(in, /*with_actors=*/true, with_values);
  mask_.resize(actors_.size());
  for (int k = 0; k < num_networks(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    mask_input(k, in.mask.data(), in.envs, mask_[uk]);
    masked_log_softmax<float>(acache_[uk].out, mask_[uk], logp_);
    for (Eigen::Index j = 0; j < logp_.rows(); ++j) {
      const std::size_t s = sample_index(k, static_cast<std::size_t>(j));
      const int a = sample_masked<float>(logp_, mask_[uk], j, act_rng_);
      actions[s] = a;
      log_probs[s] = logp_(j, a);
      if (with_values) values_out[s] = ccache_[uk].out(j, 0);
    }
  }
}

void Ppo::act_greedy(const StepBatch& in, std::span<std::int32_t> actions) {
  for (int k = 0; k < num_networks(); ++k) {
    actor_input(k, in.obs.data(), in.envs, in_);
    mask_input(k, in.mask.data(), in.envs, mask1_);
    actors_[static_cast<std::size_t>(k)].forward(in_, cache_);
    for (Eigen::Index j = 0; j < cache_.out.rows(); ++j) {
      actions[sample_index(k, static_cast<std::size_t>(j))] =
          argmax_masked<float>(cache_.out, mask1_, j);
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
  mask1_ = Eigen::Map<const MaskMatrix>(mask.data(), 1, task_.num_actions);
  actors_[static_cast<std::size_t>(k)].forward(in_, cache_);
  return argmax_masked<float>(cache_.out, mask1_, 0);
}

void Ppo::values(const StepBatch& in, std::span<float> out) {
  forward_all(in, /*with_actors=*/false, /*with_critics=*/true);
  for (int k = 0; k < num_networks(); ++k) {
    const auto& o = ccache_[static_cast<std::size_t>(k)].out;
    for (Eigen::Index j = 0; j < o.rows(); ++j) {
      out[sample_index(k, static_cast<std::size_t>(j))] = o(j, 0);
    }
  }
}

namespace {
// Minibatch `mbi` of `minibatches` over an order of `samples` indices.
std::vector<Eigen::Index> minibatch(const std::vector<Eigen::Index>& perm, int mbi,
                                    int minibatches) {
  const auto samples = static_cast<Eigen::Index>(perm.size());
  const Eigen::Index size = (samples + minibatches - 1) / minibatches;
  const Eigen::Index lo = std::min(samples, mbi * size);
  const Eigen::Index hi = std::min(samples, lo + size);
  return {perm.begin() + lo, perm.begin() + hi};
}
}  // namespace

void Ppo::update_actor(int k, const Batch& b, ActorWork& w, PpoStats& st) {
  // L = -mean(min(rho A, clip(rho) A)) - c_ent mean(H), one Adam step per minibatch.
  auto& actor = actors_[static_cast<std::size_t>(k)];
  const ParamList<float> ap = actor.params();
  MatrixF& xb = w.xb;
  MatrixF& logp = w.logp;
  MatrixF& dlogits = w.dlogits;
  MaskMatrix& mb = w.mb;
  Net<float>::Cache& ac = w.cache;
  const bool whole = b.whole;
  for (int epoch = 0; epoch < cfg_.epochs; ++epoch) {
    for (int mbi = 0; mbi < cfg_.minibatches; ++mbi) {
      const std::vector<Eigen::Index> idx =
          minibatch(b.perm[static_cast<std::size_t>(epoch)], mbi, cfg_.minibatches);
      const auto bsz = static_cast<Eigen::Index>(idx.size());
      if (bsz == 0) continue;
      if (!whole) {
        xb = b.x(idx, Eigen::all);
        mb = b.m(idx, Eigen::all);
      }
      const MatrixF& xin = whole ? b.x : xb;
      const MaskMatrix& mask_in = whole ? b.m : mb;
      actor.forward(xin, ac);
      masked_log_softmax<float>(ac.out, mask_in, logp);
      const double inv = 1.0 / static_cast<double>(bsz);
      Eigen::VectorXf& c_logp = w.c_logp;
      c_logp.resize(bsz);
      Eigen::VectorXf& c_ent = w.c_ent;
      c_ent.setConstant(bsz, static_cast<float>(-cfg_.entropy_coef * inv));
      Eigen::VectorXi& ab = w.ab;
      ab.resize(bsz);
      Eigen::VectorXf& h = w.h;
      double pl = 0, ent = 0, kl = 0, clipped = 0;
      for (Eigen::Index j = 0; j < bsz; ++j) {
        const Eigen::Index s = idx[static_cast<std::size_t>(j)];
        ab(j) = b.act(s);
        const double lp = logp(j, b.act(s));
        double dlp = 0;
        if (imitating_) {
          pl -= lp;  // cross-entropy of the teacher's label
          dlp = -1;
        } else {
          pl += clipped_surrogate_loss(lp, b.old_logp(s), b.adv(s), cfg_.clip, &dlp);
        }
        c_logp(j) = static_cast<float>(dlp * inv);
        kl += static_cast<double>(b.old_logp(s)) - lp;
        clipped += std::abs(std::exp(lp - static_cast<double>(b.old_logp(s))) - 1) > cfg_.clip ? 1 : 0;
      }
      masked_entropy<float>(logp, mask_in, h);
      ent = static_cast<double>(h.sum());
      masked_categorical_backward<float>(logp, mask_in, ab, c_logp, c_ent, dlogits);
      if (!imitating_ && anchor_ > 0) {
        // + anchor x mean(-log pi(label)) over the samples with a label (set_anchor()).
        Eigen::VectorXi& lb = w.lb;
        Eigen::VectorXf& c_anchor = w.c_anchor;
        lb.resize(bsz);
        c_anchor.resize(bsz);
        w.zero.setZero(bsz);
        double ce = 0;
        for (Eigen::Index j = 0; j < bsz; ++j) {
          const int l = b.label(idx[static_cast<std::size_t>(j)]);
          lb(j) = l >= 0 ? l : 0;
          c_anchor(j) = l >= 0 ? static_cast<float>(-anchor_ * inv) : 0.0f;
          if (l >= 0) ce -= logp(j, l);
        }
        masked_categorical_backward<float>(logp, mask_in, lb, c_anchor, w.zero, w.danchor);
        dlogits += w.danchor;
        st.anchor_loss += ce * inv;
      }
      actor.backward(xin, ac, dlogits);
      const double anorm = grad_norm(ap);
      st.actor_grad_norm += anorm;
      actor_opt_[static_cast<std::size_t>(k)].step(ap, clip_scale<float>(anorm, cfg_.max_grad_norm));
      st.policy_loss += pl * inv;
      st.entropy += ent * inv;
      st.approx_kl += kl * inv;
      st.clip_fraction += clipped * inv;
    }
  }
}

void Ppo::update_critic(int k, const Batch& b, CriticWork& w, PpoStats& st) {
  // L = c_v mean(max(huber(R - V), huber(R - V_clipped))) in normalised units; the value
  // normaliser folds in each minibatch's returns first (official MAPPO).
  auto& critic = critics_[static_cast<std::size_t>(k)];
  auto& vn = value_norm_[static_cast<std::size_t>(k)];
  const ParamList<float> cp = critic.params();
  MatrixF& cxb = w.cxb;
  MatrixF& dv = w.dv;
  Net<float>::Cache& cc = w.cache;
  const bool whole = b.whole;
  std::vector<float>& gb = w.returns;
  for (int epoch = 0; epoch < cfg_.epochs; ++epoch) {
    for (int mbi = 0; mbi < cfg_.minibatches; ++mbi) {
      const std::vector<Eigen::Index> idx =
          minibatch(b.perm[static_cast<std::size_t>(epoch)], mbi, cfg_.minibatches);
      const auto bsz = static_cast<Eigen::Index>(idx.size());
      if (bsz == 0) continue;
      if (!whole) cxb = b.cx(idx, Eigen::all);
      const MatrixF& cxin = whole ? b.cx : cxb;
      critic.forward(cxin, cc);
      if (cfg_.value_norm) {
        gb.resize(static_cast<std::size_t>(bsz));
        for (Eigen::Index j = 0; j < bsz; ++j) {
          gb[static_cast<std::size_t>(j)] = b.ret(idx[static_cast<std::size_t>(j)]);
        }
        vn.update(gb);
      }
      dv.resize(bsz, 1);
      double vl = 0;
      const double inv = 1.0 / static_cast<double>(bsz);
      for (Eigen::Index j = 0; j < bsz; ++j) {
        const Eigen::Index s = idx[static_cast<std::size_t>(j)];
        const double target = cfg_.value_norm ? vn.normalize(b.ret(s)) : b.ret(s);
        double grad = 0;
        vl += clipped_value_loss(cc.out(j, 0), b.old_v(s), target, cfg_.clip, cfg_.huber_delta,
                                 cfg_.clip_value_loss, &grad);
        dv(j, 0) = static_cast<float>(cfg_.value_loss_coef * grad * inv);
      }
      critic.backward(cxin, cc, dv);
      const double cnorm = grad_norm(cp);
      st.critic_grad_norm += cnorm;
      critic_opt_[static_cast<std::size_t>(k)].step(cp, clip_scale<float>(cnorm, cfg_.max_grad_norm));
      st.value_loss += vl * inv;
    }
  }
}

PpoStats Ppo::update(const Rollout& r) {
  COSEARCH_ASSERT(r.spec == task_, "Ppo::update: rollout of another task");
  const std::size_t total = static_cast<std::size_t>(r.steps) * r.envs * task_.num_agents;
  std::vector<float> adv(total), ret(total);
  compute_advantages(r, adv, ret);
  // Per network: its inputs, and a minibatch order per epoch drawn up front, so that the
  // networks can update side by side without sharing the random stream.
  const int nets = num_networks();
  batches_.resize(static_cast<std::size_t>(nets));
  // Workspaces per thread, not per network: the activations of one conv network over a
  // 500-step rollout take hundreds of MB, and a thread updates its networks one at a time.
  actor_work_.resize(static_cast<std::size_t>(num_threads()));
  critic_work_.resize(static_cast<std::size_t>(num_threads()));
  const bool aggregate = imitating_ && memory_capacity_ > 0;
  if (!imitating_ && !memory_.empty()) {
    memory_.clear();  // imitation is over: PPO learns from its own rollouts
    memory_.shrink_to_fit();
  }
  if (aggregate) memory_.resize(static_cast<std::size_t>(nets));
  for (int k = 0; k < nets; ++k) {
    fill_batch(k, r, adv, ret);
    if (aggregate) remember(k);
  }
  const PpoStats stats = update_networks();
  ++updates_;
  return stats;
}

void Ppo::set_imitation_memory(int samples) {
  if (samples < 0) throw Error("ppo: imitation memory must be >= 0 samples");
  memory_capacity_ = samples;
  memory_.clear();
}

void Ppo::set_anchor(double coef) {
  if (!(coef >= 0) || !std::isfinite(coef)) throw Error("ppo: the anchor must be finite and >= 0");
  anchor_ = coef;
}

void Ppo::remember(int k) {
  const Batch& b = batches_[static_cast<std::size_t>(k)];
  Memory& mem = memory_[static_cast<std::size_t>(k)];
  Batch& d = mem.data;
  const Eigen::Index cap = memory_capacity_;
  if (d.x.rows() != cap || d.x.cols() != b.x.cols()) {  // first use: allocate it all once
    d.x.resize(cap, b.x.cols());
    d.m.resize(cap, b.m.cols());
    d.act.resize(cap);
    d.old_logp.resize(cap);
    d.whole = false;
    mem.size = mem.next = 0;
  }
  const Eigen::Index rows = b.x.rows();
  for (Eigen::Index j = 0; j < rows; ++j) {
    d.x.row(mem.next) = b.x.row(j);
    d.m.row(mem.next) = b.m.row(j);
    d.act(mem.next) = b.act(j);
    d.old_logp(mem.next) = b.old_logp(j);
    mem.next = (mem.next + 1) % cap;
    mem.size = std::min(mem.size + 1, cap);
  }
  d.perm.resize(static_cast<std::size_t>(cfg_.epochs));
  const auto size = static_cast<std::size_t>(mem.size);
  for (auto& p : d.perm) {
    p.resize(static_cast<std::size_t>(rows));
    for (Eigen::Index& i : p) i = static_cast<Eigen::Index>(update_rng_.uniform_int(size));
  }
}

PpoStats Ppo::imitate(const Rollout& r, bool train_critics) {
  imitating_ = true;
  critics_frozen_ = !train_critics;
  try {
    const PpoStats stats = update(r);
    imitating_ = critics_frozen_ = false;
    return stats;
  } catch (...) {
    imitating_ = critics_frozen_ = false;
    throw;
  }
}

// GAE per (env, agent) in the reward scale: values denormalised by that agent's network.
void Ppo::compute_advantages(const Rollout& r, std::vector<float>& adv,
                             std::vector<float>& ret) const {
  const int n = task_.num_agents;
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

void Ppo::fill_batch(int k, const Rollout& r, const std::vector<float>& adv,
                     const std::vector<float>& ret) {
  const int rows = r.steps * r.envs;
  Batch& b = batches_[static_cast<std::size_t>(k)];
  actor_input(k, r.obs.data(), rows, b.x);
  // A frozen critic (imitate() without critics) reads no inputs.
  if (!critics_frozen_) critic_input(k, r.obs.data(), r.state.data(), rows, b.cx);
  mask_input(k, r.mask.data(), rows, b.m);
  const auto samples = static_cast<Eigen::Index>(b.x.rows());
  b.act.resize(samples);
  b.label.resize(samples);
  b.old_logp.resize(samples);
  b.old_v.resize(samples);
  b.adv.resize(samples);
  b.ret.resize(samples);
  for (Eigen::Index j = 0; j < samples; ++j) {
    const std::size_t s = sample_index(k, static_cast<std::size_t>(j));
    b.act(j) = r.action[s];
    b.label(j) = r.label.empty() ? -1 : r.label[s];
    b.old_logp(j) = r.log_prob[s];
    b.old_v(j) = r.value[s];
    b.adv(j) = adv[s];
    b.ret(j) = ret[s];
  }
  if (cfg_.normalize_advantages && samples > 1) {
    // Official MAPPO: (A - mean) / (std + 1e-5), population std over the whole batch.
    const Eigen::VectorXd ad = b.adv.cast<double>();
    const double mean = ad.mean();
    const double var = (ad.array() - mean).square().mean();
    b.adv = ((ad.array() - mean) / (std::sqrt(var) + 1e-5)).cast<float>();
  }
  b.whole = cfg_.minibatches == 1;
  b.perm.resize(static_cast<std::size_t>(cfg_.epochs));
  std::vector<Eigen::Index> perm(static_cast<std::size_t>(samples));
  std::iota(perm.begin(), perm.end(), Eigen::Index{0});
  for (auto& p : b.perm) {
    if (cfg_.minibatches > 1) {
      for (std::size_t j = perm.size(); j > 1; --j) {
        std::swap(perm[j - 1], perm[update_rng_.uniform_int(j)]);
      }
    }
    p = perm;
  }
}

PpoStats Ppo::update_networks() {
  const int nets = num_networks();
  std::vector<PpoStats> part(static_cast<std::size_t>(2 * nets));
  const int threads = num_threads();
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1 && nets > 1)
  for (int task = 0; task < 2 * nets; ++task) {
    const auto k = static_cast<std::size_t>(task / 2);
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    if (task % 2 == 0) {
      const Batch& b = memory_.empty() ? batches_[k] : memory_[k].data;
      update_actor(task / 2, b, actor_work_[me], part[static_cast<std::size_t>(task)]);
    } else if (!critics_frozen_) {
      update_critic(task / 2, batches_[k], critic_work_[me], part[static_cast<std::size_t>(task)]);
    }
  }
  PpoStats stats;
  for (const PpoStats& p : part) {
    stats.policy_loss += p.policy_loss;
    stats.value_loss += p.value_loss;
    stats.entropy += p.entropy;
    stats.approx_kl += p.approx_kl;
    stats.clip_fraction += p.clip_fraction;
    stats.actor_grad_norm += p.actor_grad_norm;
    stats.critic_grad_norm += p.critic_grad_norm;
    stats.anchor_loss += p.anchor_loss;
  }
  const double count = static_cast<double>(nets) * cfg_.epochs * cfg_.minibatches;
  stats.policy_loss /= count;
  stats.value_loss /= count;
  stats.entropy /= count;
  stats.approx_kl /= count;
  stats.clip_fraction /= count;
  stats.actor_grad_norm /= count;
  stats.critic_grad_norm /= count;
  stats.anchor_loss /= count;
  return stats;
}

}  // namespace cosearch::learning
