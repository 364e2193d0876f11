#include "learning/policy.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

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

TEST(ExportPolicy, PlaysAsTheCheckpointWithItsProvenanceInASixthOfTheBytes) {
  // A MAPPO bandit checkpoint (actor 3-64-64-4 and critic 3-64-64-1, each with two Adam
  // moments) and its policy file: the same greedy action in every context, the provenance
  // kept, and the file holds the actor alone: 4,676 of the checkpoint's 27,471 floats.
  const std::string ckpt = temp_path("bandit.ckpt");
  const std::string policy = temp_path("bandit.policy.ckpt");
  TrainerConfig cfg{.algorithm = Algorithm::kMappo, .episodes = 10 * 128, .num_envs = 16,
                    .rollout_steps = 8, .seed = 3, .checkpoint_path = ckpt};
  train([](int) { return std::make_unique<testing::BanditTask>(); }, cfg);
  export_policy(ckpt, policy, "trained by: a test\n");
  const auto a = Policy::load(ckpt);
  const auto b = Policy::load(policy);
  EXPECT_EQ(a->provenance(), "");
  EXPECT_EQ(b->provenance(), "trained by: a test\n");
  EXPECT_EQ(b->algorithm(), Algorithm::kMappo);
  EXPECT_EQ(b->spec(), a->spec());
  const std::vector<std::uint8_t> mask{1, 1, 1, 0};
  for (int c = 0; c < 3; ++c) {
    std::vector<float> obs(3, 0.0f);
    obs[static_cast<std::size_t>(c)] = 1.0f;
    EXPECT_EQ(b->act(0, obs, mask), a->act(0, obs, mask)) << "context " << c;
    EXPECT_EQ(b->act(0, obs, mask), (c + 1) % 3) << "context " << c;
  }
  const double ratio = static_cast<double>(std::filesystem::file_size(policy)) /
                       static_cast<double>(std::filesystem::file_size(ckpt));
  EXPECT_LT(ratio, 0.25);
  EXPECT_GT(ratio, 0.1);
  // A policy file is not a checkpoint to export again.
  EXPECT_THROW(export_policy(policy, temp_path("again.ckpt"), ""), Error);
  std::remove(ckpt.c_str());
  std::remove(policy.c_str());
}

TEST(ExportPolicy, RefusesQmixCheckpoints) {
  const std::string ckpt = temp_path("qmix.ckpt");
  TrainerConfig cfg{.algorithm = Algorithm::kQmix, .episodes = 20, .num_envs = 1,
                    .rollout_steps = 0, .seed = 3, .checkpoint_path = ckpt};
  train([](int) { return std::make_unique<testing::MatrixGameTask>(); }, cfg);
  EXPECT_THROW(export_policy(ckpt, temp_path("qmix.policy"), ""), Error);
  std::remove(ckpt.c_str());
}

}  // namespace
}  // namespace cosearch::learning
