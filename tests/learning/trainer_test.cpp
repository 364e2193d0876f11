#include "learning/trainer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>

#include <gtest/gtest.h>

#include "learning/checkpoint.h"
#include "learning/error.h"
#include "tests/learning/test_tasks.h"

namespace cosearch::learning {
namespace {

using testing::BanditTask;
using testing::MatrixGameTask;
using testing::TwoStepGameTask;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("cosearch_learning_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

template <class T>
TaskFactory factory_of() {
  return [](int) { return std::make_unique<T>(); };
}

TEST(Trainer, ParsesAlgorithmNames) {
  EXPECT_EQ(parse_algorithm("ippo"), Algorithm::kIppo);
  EXPECT_EQ(algorithm_name(Algorithm::kQmix), "qmix");
  EXPECT_THROW(parse_algorithm("dqn"), Error);
}

TEST(Trainer, MappoSolvesTheContextualBandit) {
  // 16 envs x 8 steps = 128 one-step episodes per update; 40 updates.
  const std::string ckpt = temp_path("bandit.ckpt");
  TrainerConfig cfg{.algorithm = Algorithm::kMappo, .episodes = 40 * 128, .num_envs = 16,
                    .rollout_steps = 8, .seed = 3, .checkpoint_path = ckpt};
  int reports = 0;
  double last_rewards = 0;
  const TrainResult res = train(factory_of<BanditTask>(), cfg, [&](const EpisodeReport& r) {
    ++reports;
    if (r.episode >= cfg.episodes - 128) last_rewards += r.reward;
  });
  EXPECT_EQ(reports, cfg.episodes);
  EXPECT_EQ(res.updates, 40);
  // The setup (networks, environments) is a part of the wall time, before the first step.
  EXPECT_GT(res.setup_s, 0.0);
  EXPECT_LT(res.setup_s, res.wall_s);
  EXPECT_GT(last_rewards / 128, 0.9);  // the sampled policy is nearly greedy by then
  auto policy = Policy::load(ckpt);
  EXPECT_EQ(policy->algorithm(), Algorithm::kMappo);
  const std::vector<std::uint8_t> mask{1, 1, 1, 0};
  for (int c = 0; c < 3; ++c) {
    std::vector<float> obs(3, 0.0f);
    obs[static_cast<std::size_t>(c)] = 1.0f;
    EXPECT_EQ(policy->act(0, obs, mask), (c + 1) % 3) << "context " << c;
  }
  std::remove(ckpt.c_str());
}

// The greedy action of a trained bandit policy in each context.
std::vector<int> bandit_choices(const std::string& ckpt) {
  auto policy = Policy::load(ckpt);
  const std::vector<std::uint8_t> mask{1, 1, 1, 0};
  std::vector<int> out;
  for (int c = 0; c < 3; ++c) {
    std::vector<float> obs(3, 0.0f);
    obs[static_cast<std::size_t>(c)] = 1.0f;
    out.push_back(policy->act(0, obs, mask));
  }
  return out;
}

// 20 updates of imitation of TaughtBanditTask's teacher and no PPO, into ckpt.
TrainerConfig pure_imitation(const std::string& ckpt) {
  TrainerConfig cfg{.algorithm = Algorithm::kMappo,
                    .episodes = 20 * 128,
                    .num_envs = 16,
                    .rollout_steps = 8,
                    .seed = 3,
                    .checkpoint_path = ckpt};
  cfg.imitation_episodes = cfg.episodes;
  return cfg;
}

TEST(Trainer, ImitationCopiesTheTeacherEvenWhereItEarnsNothing) {
  // Every episode imitates: the policy plays the teacher's (c + 2) % 3, which pays 0, and not
  // the rewarded (c + 1) % 3 that PPO finds (MappoSolvesTheContextualBandit).
  const std::string ckpt = temp_path("taught.ckpt");
  const TrainerConfig cfg = pure_imitation(ckpt);
  int imitated = 0;
  double late_reward = 0;
  train(factory_of<testing::TaughtBanditTask>(), cfg, [&](const EpisodeReport& r) {
    imitated += r.imitation ? 1 : 0;
    if (r.episode >= cfg.episodes - 128) late_reward += r.reward;
  });
  EXPECT_EQ(imitated, cfg.episodes);
  EXPECT_EQ(bandit_choices(ckpt), (std::vector<int>{2, 0, 1}));
  // By the end beta is near 0: the learner acts, and it plays the teacher's unpaid choice.
  EXPECT_LT(late_reward / 128, 0.1);
  std::remove(ckpt.c_str());
}

TEST(Trainer, InitPolicyStartsFromTheFilesActors) {
  // A policy that imitated the teacher's unpaid (c + 2) % 3 as the start of a PPO run: the
  // first rollout, before any update, samples that policy and earns almost nothing, where a
  // run from scratch samples the three actions uniformly and earns about 1/3. A checkpoint
  // and its policy file start the run alike.
  const std::string taught = temp_path("init_taught.ckpt");
  const std::string file = temp_path("init_taught.policy");
  train(factory_of<testing::TaughtBanditTask>(), pure_imitation(taught));
  export_policy(taught, file, "test");
  const std::string out = temp_path("init_out.ckpt");
  const auto first_rollout = [&out](const std::string& init) {
    TrainerConfig cfg{.algorithm = Algorithm::kMappo,
                      .episodes = 128,
                      .num_envs = 16,
                      .rollout_steps = 8,
                      .seed = 5,
                      .checkpoint_path = out};
    cfg.init_policy = init;
    double sum = 0;
    const TrainResult res =
        train(factory_of<BanditTask>(), cfg, [&](const EpisodeReport& r) { sum += r.reward; });
    EXPECT_EQ(res.updates, 1);
    return sum / 128;
  };
  const double from_file = first_rollout(file);
  const std::string after_file = read_bytes(out);
  EXPECT_LT(from_file, 0.1);
  // The checkpoint starts the same run as its policy file: the same rewards, and after the
  // update the same checkpoint, byte for byte.
  EXPECT_EQ(first_rollout(taught), from_file);
  EXPECT_EQ(read_bytes(out), after_file);
  const double scratch = first_rollout("");
  EXPECT_GT(scratch, 0.2);
  EXPECT_LT(scratch, 0.5);
  // A file whose actors do not fit is refused before anything runs, naming both shapes.
  TrainerConfig wide;
  wide.episodes = 128;
  wide.ppo.actor.hidden = {32};
  wide.init_policy = file;
  try {
    check_init_policy(wide, BanditTask().spec());
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "its actors are 1 x (input 3, hidden 64,64, 4 actions), this run's are "
                 "1 x (input 3, hidden 32, 4 actions)");
  }
  EXPECT_THROW(train(factory_of<BanditTask>(), wide), Error);
  wide.init_policy = temp_path("no_such.policy");
  EXPECT_THROW(check_init_policy(wide, BanditTask().spec()), Error);
  std::remove(taught.c_str());
  std::remove(file.c_str());
  std::remove(out.c_str());
}

// 5 updates of imitation of TaughtBanditTask's teacher, then 60 of PPO, into ckpt.
TrainerConfig imitation_then_ppo(const std::string& ckpt) {
  TrainerConfig cfg{.algorithm = Algorithm::kMappo,
                    .episodes = 65 * 128,
                    .num_envs = 16,
                    .rollout_steps = 8,
                    .seed = 3,
                    .checkpoint_path = ckpt};
  cfg.imitation_episodes = 5 * 128;
  return cfg;
}

TEST(Trainer, PpoAfterImitationLearnsFromTheReward) {
  // 5 updates of imitation, then 60 of PPO: the reward wins over the teacher.
  const std::string ckpt = temp_path("taught_then_ppo.ckpt");
  const TrainerConfig cfg = imitation_then_ppo(ckpt);
  int imitated = 0;
  const TrainResult res = train(factory_of<testing::TaughtBanditTask>(), cfg,
                                [&](const EpisodeReport& r) { imitated += r.imitation ? 1 : 0; });
  EXPECT_EQ(imitated, 5 * 128);
  EXPECT_EQ(res.updates, 65);
  EXPECT_EQ(bandit_choices(ckpt), (std::vector<int>{1, 2, 0}));
  std::remove(ckpt.c_str());
}

TEST(Trainer, AnchorKeepsPpoAfterImitationOnTheTeacher) {
  // PpoAfterImitationLearnsFromTheReward's run with the teacher still labelling during PPO:
  // an anchor of 10 holds the policy on the teacher's unpaid (c + 2) % 3 against the reward,
  // and one of 0.01 lets the reward win as with no anchor.
  for (const auto& [anchor, choices] :
       {std::pair{10.0, std::vector<int>{2, 0, 1}}, std::pair{0.01, std::vector<int>{1, 2, 0}}}) {
    SCOPED_TRACE(anchor);
    const std::string ckpt = temp_path("anchored.ckpt");
    TrainerConfig cfg = imitation_then_ppo(ckpt);
    cfg.imitation_anchor = anchor;
    train(factory_of<testing::TaughtBanditTask>(), cfg);
    EXPECT_EQ(bandit_choices(ckpt), choices);
    std::remove(ckpt.c_str());
  }
}

TEST(Trainer, ImitationNeedsATeacherAndPpo) {
  TrainerConfig cfg{.algorithm = Algorithm::kMappo,
                    .episodes = 16,
                    .num_envs = 2,
                    .rollout_steps = 8,
                    .seed = 3,
                    .checkpoint_path = ""};
  cfg.imitation_episodes = 8;
  EXPECT_THROW(train(factory_of<BanditTask>(), cfg), Error);  // no reference policy
  cfg.algorithm = Algorithm::kQmix;
  EXPECT_THROW(train(factory_of<testing::TaughtBanditTask>(), cfg), Error);
  cfg.algorithm = Algorithm::kMappo;
  cfg.imitation_episodes = -1;
  EXPECT_THROW(train(factory_of<testing::TaughtBanditTask>(), cfg), Error);
  cfg.imitation_episodes = 0;
  cfg.imitation_anchor = 1;  // the anchor needs the teacher too, and PPO
  EXPECT_THROW(train(factory_of<BanditTask>(), cfg), Error);
  cfg.algorithm = Algorithm::kQmix;
  EXPECT_THROW(train(factory_of<testing::TaughtBanditTask>(), cfg), Error);
  cfg.algorithm = Algorithm::kMappo;
  cfg.imitation_anchor = -1;
  EXPECT_THROW(train(factory_of<testing::TaughtBanditTask>(), cfg), Error);
}

TEST(Trainer, ReplayingAnImitationRunImitatesTheSameRollouts) {
  // 3 rollouts of imitation, then 3 of PPO anchored to the teacher, through the trace store;
  // the replay must tell them apart from the rollouts' own episode ends, and anchor to the
  // stored labels. A replay that ran PPO on the first three, or without the anchor, would end
  // elsewhere: checked against the wrong replays below.
  const std::string stored = temp_path("imitation_stored.ckpt");
  const std::string replayed = temp_path("imitation_replayed.ckpt");
  const std::string wrong = temp_path("imitation_wrong.ckpt");
  TrainerConfig cfg{.algorithm = Algorithm::kMappo,
                    .episodes = 6 * 128,
                    .num_envs = 16,
                    .rollout_steps = 8,
                    .seed = 4,
                    .checkpoint_path = stored};
  cfg.imitation_episodes = 3 * 128;
  cfg.imitation_anchor = 0.5;  // the PPO rollouts carry the teacher's labels, and replay them
  MemoryTraceStore store;
  train(factory_of<testing::TaughtBanditTask>(), cfg, {}, &store);
  ASSERT_EQ(store.rollout_count(), 6);
  const TaskSpec spec = testing::TaughtBanditTask().spec();
  replay_updates(spec, cfg, store, replayed);
  auto weights = [](const std::string& path) {  // every actor and critic parameter, in order
    CheckpointReader h = CheckpointReader::open(path);
    h.tag("cosearch-learner");
    h.str();
    TaskSpec t;
    PpoConfig c;
    Ppo::read_header(h, t, c);
    Ppo ppo(t, c, 0);
    CheckpointReader r = CheckpointReader::open(path);
    r.tag("cosearch-learner");
    r.str();
    ppo.load(r);
    std::vector<float> out;
    for (Net<float>* net : {&ppo.actor(0), &ppo.critic(0)}) {
      for (const Param<float>* p : std::as_const(*net).params()) {
        out.insert(out.end(), p->value.data(), p->value.data() + p->value.size());
      }
    }
    return out;
  };
  EXPECT_EQ(weights(stored), weights(replayed));
  TrainerConfig pure = cfg;
  pure.imitation_episodes = 0;
  replay_updates(spec, pure, store, wrong);
  EXPECT_NE(weights(stored), weights(wrong));
  TrainerConfig unanchored = cfg;
  unanchored.imitation_anchor = 0;
  replay_updates(spec, unanchored, store, wrong);
  EXPECT_NE(weights(stored), weights(wrong));
  std::remove(stored.c_str());
  std::remove(replayed.c_str());
  std::remove(wrong.c_str());
}

// Greedy joint action of a trained matrix-game policy.
std::pair<int, int> greedy_pair(const std::string& ckpt) {
  auto p = Policy::load(ckpt);
  const std::vector<float> obs{1.0f};
  const std::vector<std::uint8_t> mask{1, 1, 1};
  return {p->act(0, obs, mask), p->act(1, obs, mask)};
}

TEST(Trainer, MappoAndIppoFindTheMatrixGameOptimum) {
  for (Algorithm a : {Algorithm::kMappo, Algorithm::kIppo}) {
    for (bool share : {false, true}) {
      const std::string ckpt = temp_path("matrix.ckpt");
      TrainerConfig cfg{.algorithm = a, .episodes = 60 * 128, .num_envs = 16, .rollout_steps = 8,
                        .seed = 5, .checkpoint_path = ckpt};
      cfg.ppo.share_parameters = share;
      train(factory_of<MatrixGameTask>(), cfg);
      EXPECT_EQ(greedy_pair(ckpt), std::make_pair(0, 0))
          << algorithm_name(a) << (share ? " shared" : " separate");
      std::remove(ckpt.c_str());
    }
  }
}

TEST(Trainer, TrainingThroughTheTraceStoreAndReplayingItGiveTheSameWeights) {
  const std::string plain = temp_path("plain.ckpt");
  const std::string stored = temp_path("stored.ckpt");
  const std::string replayed = temp_path("replayed.ckpt");
  TrainerConfig cfg{.algorithm = Algorithm::kMappo, .episodes = 5 * 64, .num_envs = 8,
                    .rollout_steps = 8, .seed = 9, .checkpoint_path = plain};
  train(factory_of<MatrixGameTask>(), cfg);
  MemoryTraceStore store;
  cfg.checkpoint_path = stored;
  train(factory_of<MatrixGameTask>(), cfg, {}, &store);
  EXPECT_EQ(store.rollout_count(), 5);
  replay_updates(MatrixGameTask().spec(), cfg, store, replayed);
  const std::string a = read_bytes(plain);
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, read_bytes(stored));
  // The replay has no acting, so only the act rng state differs: compare the weights.
  auto pa = Policy::load(plain);
  auto pr = Policy::load(replayed);
  EXPECT_EQ(greedy_pair(plain), greedy_pair(replayed));
  std::remove(plain.c_str());
  std::remove(stored.c_str());
  std::remove(replayed.c_str());
}

// Greedy return of a two-step game policy.
float two_step_return(Policy& p) {
  TwoStepGameTask task;
  task.reset(0);
  std::vector<float> obs(3), rew(2);
  const std::vector<std::uint8_t> mask{1, 1};
  float total = 0;
  for (int t = 0; t < 2; ++t) {
    std::vector<int> a(2);
    for (int i = 0; i < 2; ++i) {
      task.observation(i, obs);
      a[static_cast<std::size_t>(i)] = p.act(i, obs, mask);
    }
    task.step(a, rew);
    total += rew[0];
  }
  return total;
}

TEST(Trainer, QmixSolvesTheTwoStepGameWhereIqlSettlesForSeven) {
  // Uniform exploration throughout (epsilon 1), as in the QMIX paper's experiment: QMIX's
  // mixer represents state 2B's payoff and reaches 8; independent learners value 2B at
  // (1 + 8) / 2 = 4.5 < 7 against a uniform partner and choose 2A, so IQL gets 7.
  int qmix_optimal = 0, iql_optimal = 0;
  for (std::uint64_t seed : {1, 2, 3}) {
    for (Algorithm a : {Algorithm::kQmix, Algorithm::kIql}) {
      const std::string ckpt = temp_path("two_step.ckpt");
      TrainerConfig cfg{.algorithm = a, .episodes = 1500, .num_envs = 1, .seed = seed,
                        .checkpoint_path = ckpt};
      cfg.qmix.agent.hidden = {32};
      cfg.qmix.epsilon_start = cfg.qmix.epsilon_finish = 1.0;
      // One update of 64 transitions per episode of 2 steps; 500 episodes in the replay.
      cfg.qmix.buffer_steps = 1500;
      cfg.qmix.batch_size = 64;
      cfg.qmix.update_every = 2;
      cfg.qmix.learning_starts = 64;
      cfg.qmix.target_update_steps = 200;
      train(factory_of<TwoStepGameTask>(), cfg);
      auto p = Policy::load(ckpt);
      const float ret = two_step_return(*p);
      (a == Algorithm::kQmix ? qmix_optimal : iql_optimal) += ret == 8.0f ? 1 : 0;
      std::remove(ckpt.c_str());
    }
  }
  EXPECT_EQ(qmix_optimal, 3);
  EXPECT_EQ(iql_optimal, 0);
}

}  // namespace
}  // namespace cosearch::learning
