#include "learning/algo/ppo.h"

#include <cmath>

#include <gtest/gtest.h>

#include "learning/error.h"
#include "learning/nn/categorical.h"
#include "tests/learning/test_tasks.h"

namespace cosearch::learning {
namespace {

using testing::BanditTask;

// A rollout of `steps` one-step bandit episodes acted by `ppo` (context from the step index).
Rollout collect(Ppo& ppo, int steps, std::uint64_t seed) {
  BanditTask task;
  Rollout r;
  r.resize(steps, 1, task.spec());
  std::vector<float> obs(3), state(3), v(1), rew(1);
  std::vector<std::uint8_t> mask(4);
  for (int t = 0; t < steps; ++t) {
    task.reset(seed + static_cast<std::uint64_t>(t));
    task.observation(0, obs);
    task.state(state);
    task.action_mask(0, mask);
    const auto ts = static_cast<std::size_t>(t);
    std::copy(obs.begin(), obs.end(), r.obs.begin() + static_cast<std::ptrdiff_t>(3 * ts));
    std::copy(state.begin(), state.end(), r.state.begin() + static_cast<std::ptrdiff_t>(3 * ts));
    std::copy(mask.begin(), mask.end(), r.mask.begin() + static_cast<std::ptrdiff_t>(4 * ts));
    StepBatch b{1, obs, mask, state};
    ppo.act(b, std::span<std::int32_t>(&r.action[ts], 1), std::span<float>(&r.log_prob[ts], 1),
            std::span<float>(&r.value[ts], 1));
    task.step(std::vector<int>{r.action[ts]}, rew);
    r.reward[ts] = rew[0];
    r.terminated[ts] = 1;
  }
  return r;
}

std::vector<float> all_weights(Ppo& p) {
  std::vector<float> w;
  for (int k = 0; k < p.num_networks(); ++k) {
    for (Net<float>* n : {&p.actor(k), &p.critic(k)}) {
      for (const Param<float>* q : n->params()) {
        w.insert(w.end(), q->value.data(), q->value.data() + q->value.size());
      }
    }
  }
  return w;
}

TEST(Ppo, ValidateNamesTheKeyAndRange) {
  PpoConfig c;
  c.clip = 1.5;
  c.epochs = 0;
  const ConfigProblems p = validate(c);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].key, "ppo.epochs");
  EXPECT_EQ(p[1].key, "ppo.clip");
  EXPECT_EQ(p[1].what, "must be in (0, 1)");
}

TEST(Ppo, NeverActsOnAMaskedAction) {
  Ppo ppo(BanditTask().spec(), PpoConfig{}, 3);
  const Rollout r = collect(ppo, 2000, 1);
  for (std::int32_t a : r.action) EXPECT_NE(a, 3);
}

// The actor's probability of each allowed action in context c (BanditTask: actions 0-2).
std::vector<double> action_probs(Ppo& ppo, int c) {
  MatrixF x = MatrixF::Zero(1, 3);
  x(0, c) = 1;
  Net<float>::Cache cache;
  ppo.actor(0).forward(x, cache);
  MaskMatrix m(1, 4);
  m << 1, 1, 1, 0;
  MatrixF logp;
  masked_log_softmax<float>(cache.out, m, logp);
  return {std::exp(logp(0, 0)), std::exp(logp(0, 1)), std::exp(logp(0, 2))};
}

TEST(Ppo, ImitationMemoryLearnsFromEveryRolloutItHolds) {
  // Two rollouts of the same 64 contexts, labelled 0 and then 1. Imitating the second alone
  // learns "1" everywhere; with a memory of both (128 samples) the last update's draws hold
  // each context once under each label, so the cross-entropy's minimiser is p = 1/2 for both;
  // a memory of 64 has overwritten the first rollout, and learns "1" again.
  PpoConfig cfg;
  cfg.epochs = 400;
  cfg.actor_lr = 1e-2;
  cfg.entropy_coef = 0;
  Ppo probe(BanditTask().spec(), cfg, 5);
  Rollout a = collect(probe, 64, 1);
  Rollout b = a;
  std::fill(a.action.begin(), a.action.end(), 0);
  std::fill(b.action.begin(), b.action.end(), 1);
  for (int memory : {0, 64, 128}) {
    SCOPED_TRACE(memory);
    Ppo ppo(BanditTask().spec(), cfg, 5);
    ppo.set_imitation_memory(memory);
    ppo.imitate(a);
    ppo.imitate(b);
    for (int c = 0; c < 3; ++c) {
      const std::vector<double> p = action_probs(ppo, c);
      if (memory == 128) {
        EXPECT_NEAR(p[0], 0.5, 0.1);
        EXPECT_NEAR(p[1], 0.5, 0.1);
      } else {
        EXPECT_GT(p[1], 0.95);
      }
      EXPECT_LT(p[2], 0.02);
    }
  }
  Ppo ppo(BanditTask().spec(), cfg, 5);
  EXPECT_THROW(ppo.set_imitation_memory(-1), Error);
}

TEST(Ppo, ImitationWithoutCriticsLearnsTheSameActors) {
  // The actors' cross-entropy reads nothing of the critics: imitate(r, false) gives the same
  // actor weights as imitate(r, true), bit for bit, and leaves the critic as constructed.
  Ppo probe(BanditTask().spec(), PpoConfig{}, 5);
  const Rollout r = collect(probe, 64, 1);
  Ppo with(BanditTask().spec(), PpoConfig{}, 5), without(BanditTask().spec(), PpoConfig{}, 5);
  auto weights = [](Net<float>& net) {
    std::vector<float> w;
    for (const Param<float>* q : net.params()) {
      w.insert(w.end(), q->value.data(), q->value.data() + q->value.size());
    }
    return w;
  };
  const std::vector<float> critic0 = weights(without.critic(0));
  for (int u = 0; u < 3; ++u) {
    with.imitate(r, true);
    without.imitate(r, false);
  }
  EXPECT_EQ(weights(with.actor(0)), weights(without.actor(0)));
  EXPECT_EQ(weights(without.critic(0)), critic0);
  EXPECT_NE(weights(with.critic(0)), critic0);
}

// A rollout whose advantages all normalise to exactly 0: every step ends its episode with the
// same reward and stored value, so A = 1 - V is one number, and (A - mean) / (std + 1e-5) = 0.
Rollout without_advantages(Ppo& probe) {
  Rollout r = collect(probe, 64, 1);
  std::fill(r.reward.begin(), r.reward.end(), 1.0f);
  std::fill(r.value.begin(), r.value.end(), 0.0f);
  std::fill(r.next_value.begin(), r.next_value.end(), 0.0f);
  return r;
}

TEST(Ppo, AnchorWithoutAdvantagesIsImitationOfTheLabels) {
  // With no advantage and no entropy bonus PPO's surrogate has zero gradient, so update() with
  // an anchor of 1 and labels l learns exactly what imitate() learns from l: the same
  // cross-entropy gradient, the same Adam steps, bit for bit, actors and critics.
  PpoConfig cfg;
  cfg.entropy_coef = 0;
  Ppo probe(BanditTask().spec(), cfg, 5);
  Rollout anchored = without_advantages(probe);
  Rollout taught = anchored;
  for (std::size_t s = 0; s < anchored.label.size(); ++s) {
    anchored.label[s] = static_cast<std::int32_t>(s % 3);
    taught.action[s] = anchored.label[s];
  }
  Ppo a(BanditTask().spec(), cfg, 5), b(BanditTask().spec(), cfg, 5);
  a.set_anchor(1.0);
  const PpoStats sa = a.update(anchored);
  const PpoStats sb = b.imitate(taught);
  EXPECT_EQ(all_weights(a), all_weights(b));
  EXPECT_NEAR(sa.anchor_loss, sb.policy_loss, 1e-9);
  EXPECT_GT(sa.anchor_loss, 0.5);  // about ln 3 at the start
}

TEST(Ppo, AnchorLeavesSamplesWithoutALabelToPpo) {
  // Labels of -1 (Rollout::resize's) are not pulled toward anything: the anchored update is
  // the plain one, bit for bit; and one label moves the weights.
  Ppo probe(BanditTask().spec(), PpoConfig{}, 5);
  Rollout r = collect(probe, 64, 1);
  Ppo plain(BanditTask().spec(), PpoConfig{}, 5), anchored(BanditTask().spec(), PpoConfig{}, 5);
  anchored.set_anchor(2.0);
  plain.update(r);
  const PpoStats s = anchored.update(r);
  EXPECT_EQ(all_weights(plain), all_weights(anchored));
  EXPECT_EQ(s.anchor_loss, 0.0);
  Ppo one(BanditTask().spec(), PpoConfig{}, 5);
  one.set_anchor(2.0);
  r.label[0] = 1;
  one.update(r);
  EXPECT_NE(all_weights(plain), all_weights(one));
  EXPECT_THROW(one.set_anchor(-1), Error);
  EXPECT_THROW(one.set_anchor(std::nan("")), Error);
}

TEST(Ppo, SaveLoadRoundTripResumesWithIdenticalResults) {
  const TaskSpec spec = BanditTask().spec();
  const PpoConfig cfg{.epochs = 4, .minibatches = 2};  // minibatches: the update rng matters
  Ppo a(spec, cfg, 7);
  for (int u = 0; u < 3; ++u) a.update(collect(a, 64, 100 * static_cast<std::uint64_t>(u)));
  CheckpointWriter w;
  a.save(w);
  Ppo b(spec, cfg, 12345);  // another seed: everything must come from the checkpoint
  CheckpointReader r(w.bytes(), "memory");
  b.load(r);
  EXPECT_EQ(all_weights(a), all_weights(b));
  EXPECT_EQ(b.updates(), 3);
  for (int u = 3; u < 6; ++u) {
    const Rollout ra = collect(a, 64, 100 * static_cast<std::uint64_t>(u));
    const Rollout rb = collect(b, 64, 100 * static_cast<std::uint64_t>(u));
    EXPECT_TRUE(ra == rb) << "update " << u;  // same sampled actions: act rng restored
    a.update(ra);
    b.update(rb);
  }
  EXPECT_EQ(all_weights(a), all_weights(b));  // bit for bit
}

// Agent 0's actor weights alone, then its critic's.
std::vector<float> weights_of(Net<float>& net) {
  std::vector<float> w;
  for (const Param<float>* q : net.params()) {
    w.insert(w.end(), q->value.data(), q->value.data() + q->value.size());
  }
  return w;
}

TEST(Ppo, CopyActorsTakesTheActorsAndKeepsEverythingElse) {
  // A warm start: b gets a's trained actors, and keeps its own critics, config and streams.
  const TaskSpec spec = BanditTask().spec();
  Ppo a(spec, PpoConfig{.epochs = 4}, 7);
  for (int u = 0; u < 3; ++u) a.update(collect(a, 64, 100 * static_cast<std::uint64_t>(u)));
  Ppo b(spec, PpoConfig{.epochs = 2}, 8), fresh(spec, PpoConfig{.epochs = 2}, 8);
  b.copy_actors(a);
  EXPECT_EQ(weights_of(b.actor(0)), weights_of(a.actor(0)));
  EXPECT_EQ(weights_of(b.critic(0)), weights_of(fresh.critic(0)));
  EXPECT_NE(weights_of(b.critic(0)), weights_of(a.critic(0)));
  EXPECT_EQ(b.config().epochs, 2);
  EXPECT_EQ(b.updates(), 0);
  // The same sampled actions as a's policy would give with b's stream: b acts as a's actor.
  Ppo a_like(spec, PpoConfig{.epochs = 2}, 8);
  a_like.copy_actors(a);
  EXPECT_TRUE(collect(b, 32, 999) == collect(a_like, 32, 999));
  // Another shape is refused, naming both.
  PpoConfig wider;
  wider.actor.hidden = {64, 32};
  Ppo c(spec, wider, 1);
  try {
    c.copy_actors(a);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "its actors are 1 x (input 3, hidden 64,64, 4 actions), this run's are "
                 "1 x (input 3, hidden 64,32, 4 actions)");
  }
}

TEST(Ppo, LoadingAnotherShapeOrVersionIsAClearError) {
  const TaskSpec spec = BanditTask().spec();
  Ppo a(spec, PpoConfig{}, 1);
  CheckpointWriter w;
  a.save(w);
  PpoConfig wider;
  wider.actor.hidden = {64, 32};
  Ppo b(spec, wider, 1);
  CheckpointReader r(w.bytes(), "a.ckpt");
  try {
    b.load(r);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint a.ckpt: network layout"), std::string::npos)
        << e.what();
  }
  TaskSpec other = spec;
  other.num_actions = 5;
  Ppo c(other, PpoConfig{}, 1);
  CheckpointReader r2(w.bytes(), "a.ckpt");
  EXPECT_THROW(c.load(r2), Error);
  std::string bytes = w.bytes();
  bytes[8] = 9;  // the version field follows the 8-byte magic
  try {
    CheckpointReader r3(bytes, "old.ckpt");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "checkpoint old.ckpt: format version 9, this build reads version 1");
  }
  EXPECT_THROW(CheckpointReader("junk", "junk.ckpt"), Error);
}

}  // namespace
}  // namespace cosearch::learning
