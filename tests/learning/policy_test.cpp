#include "learning/policy.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "learning/checkpoint.h"
#include "learning/error.h"
#include "learning/trainer.h"
#include "tests/learning/test_tasks.h"

namespace cosearch::learning {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("cosearch_policy_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// Trains the MAPPO contextual bandit of MappoSolvesTheContextualBandit into `ckpt`.
void train_bandit(const std::string& ckpt) {
  TrainerConfig cfg{.algorithm = Algorithm::kMappo,
                    .episodes = 10 * 128,
                    .num_envs = 16,
                    .rollout_steps = 8,
                    .seed = 3,
                    .checkpoint_path = ckpt};
  train([](int) { return std::make_unique<testing::BanditTask>(); }, cfg);
}

// A bandit policy's greedy action in each of the three contexts.
std::vector<int> bandit_choices(Policy& p) {
  const std::vector<std::uint8_t> mask{1, 1, 1, 0};
  std::vector<int> out;
  for (int c = 0; c < 3; ++c) {
    std::vector<float> obs(3, 0.0f);
    obs[static_cast<std::size_t>(c)] = 1.0f;
    out.push_back(p.act(0, obs, mask));
  }
  return out;
}

TEST(ExportPolicy, PlaysAsTheCheckpointWithItsProvenanceInASixthOfTheBytes) {
  // A MAPPO bandit checkpoint (actor 3-64-64-4 and critic 3-64-64-1, each with two Adam
  // moments) and its policy file: the same greedy action in every context, the provenance
  // kept, and the file holds the actor alone: 4,676 of the checkpoint's 27,471 floats.
  const std::string ckpt = temp_path("bandit.ckpt");
  const std::string policy = temp_path("bandit.policy.ckpt");
  train_bandit(ckpt);
  export_policy(ckpt, policy, "trained by: a test\n");
  const auto a = Policy::load(ckpt);
  const auto b = Policy::load(policy);
  EXPECT_EQ(a->provenance(), "");
  EXPECT_EQ(b->provenance(), "trained by: a test\n");
  EXPECT_EQ(b->algorithm(), Algorithm::kMappo);
  EXPECT_EQ(b->spec(), a->spec());
  EXPECT_EQ(bandit_choices(*b), bandit_choices(*a));
  EXPECT_EQ(bandit_choices(*b), (std::vector<int>{1, 2, 0}));  // (c + 1) % 3
  const double ratio = static_cast<double>(std::filesystem::file_size(policy)) /
                       static_cast<double>(std::filesystem::file_size(ckpt));
  EXPECT_LT(ratio, 0.25);
  EXPECT_GT(ratio, 0.1);
  // A policy file is not a checkpoint to export again.
  EXPECT_THROW(export_policy(policy, temp_path("again.ckpt"), ""), Error);
  std::remove(ckpt.c_str());
  std::remove(policy.c_str());
}

TEST(ExportPolicy, HalfPrecisionRoundsEachWeightToBinary16) {
  // 0.1 is 0x2E66 in binary16, 0.0999755859375; 1/3 is 0x3555, 0.333251953125; 65504 is the
  // largest finite value, exact.
  CheckpointWriter w;
  MatrixF m(1, 3);
  m << 0.1f, 1.0f / 3.0f, 65504.0f;
  w.matrix_half(m);
  CheckpointReader r(w.bytes(), "test");
  MatrixF back(1, 3);
  r.matrix_half_into(back, "m");
  EXPECT_EQ(back(0, 0), 0.0999755859375f);
  EXPECT_EQ(back(0, 1), 0.333251953125f);
  EXPECT_EQ(back(0, 2), 65504.0f);
  MatrixF wrong(3, 1);
  CheckpointReader again(w.bytes(), "test");
  EXPECT_THROW(again.matrix_half_into(wrong, "m"), Error);

  // A half policy file: the bandit's choices unchanged, in fewer bytes.
  const std::string ckpt = temp_path("half.ckpt");
  const std::string full = temp_path("full.policy");
  const std::string half = temp_path("half.policy");
  train_bandit(ckpt);
  export_policy(ckpt, full, "");
  export_policy(ckpt, half, "", /*half=*/true);
  const auto p = Policy::load(half);
  EXPECT_EQ(bandit_choices(*p), (std::vector<int>{1, 2, 0}));
  EXPECT_LT(std::filesystem::file_size(half), std::filesystem::file_size(full) * 6 / 10);
  std::remove(ckpt.c_str());
  std::remove(full.c_str());
  std::remove(half.c_str());
}

TEST(ExportPolicy, RefusesQmixCheckpoints) {
  const std::string ckpt = temp_path("qmix.ckpt");
  TrainerConfig cfg{.algorithm = Algorithm::kQmix,
                    .episodes = 20,
                    .num_envs = 1,
                    .rollout_steps = 0,
                    .seed = 3,
                    .checkpoint_path = ckpt};
  train([](int) { return std::make_unique<testing::MatrixGameTask>(); }, cfg);
  EXPECT_THROW(export_policy(ckpt, temp_path("qmix.policy"), ""), Error);
  std::remove(ckpt.c_str());
}

}  // namespace
}  // namespace cosearch::learning
