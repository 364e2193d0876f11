// Ppo's checkpoint: the configuration and task it was built for, then each network with its
// Adam moments and value normaliser, and the random streams, in the order read back.

#include <string>

#include "learning/algo/ppo.h"
#include "learning/checkpoint.h"
#include "learning/error.h"

namespace cosearch::learning {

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

// An actor's shape for an error message: "3 x (input 5012 with a 40 x 40 x 6 map, conv 8,8,
// hidden 256,128, 9 actions)".
std::string describe(const NetSpec& n, int count) {
  const auto list = [](const std::vector<int>& v) {
    std::string out;
    for (int x : v) {
      if (!out.empty()) out.push_back(',');
      out.append(std::to_string(x));
    }
    return out.empty() ? std::string("none") : out;
  };
  std::string s = std::to_string(count) + " x (input " + std::to_string(n.input_dim);
  if (n.map.size() > 0) {
    s += " with a " + std::to_string(n.map.height) + " x " + std::to_string(n.map.width) + " x " +
         std::to_string(n.map.channels) + " map, conv " + list(n.conv_channels);
  }
  return s + ", hidden " + list(n.hidden) + ", " + std::to_string(n.output_dim) + " actions)";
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

void Ppo::write_header(CheckpointWriter& w) const {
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
}

void Ppo::save(CheckpointWriter& w) const {
  write_header(w);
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

void Ppo::check_header(CheckpointReader& r) {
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
}

void Ppo::save_actors(CheckpointWriter& w, bool half) const {
  write_header(w);
  w.tag(half ? "actors/half" : "actors");
  auto* self = const_cast<Ppo*>(this);
  for (Net<float>& net : self->actors_) {
    const ParamList<float> ps = net.params();
    w.i64(static_cast<std::int64_t>(ps.size()));
    for (Param<float>* p : ps) {
      if (half) {
        w.matrix_half(p->value);
      } else {
        w.matrix(p->value);
      }
    }
  }
  w.tag("end");
}

void Ppo::load_actors(CheckpointReader& r) {
  check_header(r);
  const std::string section = r.str();
  if (section != "actors" && section != "actors/half") {
    r.fail("expected section 'actors' or 'actors/half', found '" + section + "'");
  }
  const bool half = section == "actors/half";
  for (std::size_t k = 0; k < actors_.size(); ++k) {
    const std::string name = "actor/" + std::to_string(k);
    const ParamList<float> ps = actors_[k].params();
    r.expect_i64(static_cast<std::int64_t>(ps.size()), name + " parameter count");
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const std::string what = name + " parameter " + std::to_string(i);
      if (half) {
        r.matrix_half_into(ps[i]->value, what);
      } else {
        r.matrix_into(ps[i]->value, what);
      }
    }
  }
  r.tag("end");
}

std::string Ppo::actors_mismatch(const TaskSpec& task, const PpoConfig& cfg, const TaskSpec& other,
                                 const PpoConfig& other_cfg) {
  const auto nets = [](const TaskSpec& t, const PpoConfig& c) {
    return c.share_parameters ? 1 : t.num_agents;
  };
  const NetSpec mine = actor_spec(task, cfg), theirs = actor_spec(other, other_cfg);
  if (nets(task, cfg) == nets(other, other_cfg) && mine == theirs) return {};
  return "its actors are " + describe(theirs, nets(other, other_cfg)) + ", this run's are " +
         describe(mine, nets(task, cfg));
}

void Ppo::copy_actors(const Ppo& from) {
  const std::string why = actors_mismatch(task_, cfg_, from.task_, from.cfg_);
  if (!why.empty()) throw Error(why);
  for (std::size_t k = 0; k < actors_.size(); ++k) {
    const ParamList<float> to = actors_[k].params();
    const ParamList<float> src = const_cast<Ppo&>(from).actors_[k].params();
    for (std::size_t i = 0; i < to.size(); ++i) to[i]->value = src[i]->value;
  }
}

void Ppo::load(CheckpointReader& r) {
  check_header(r);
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
