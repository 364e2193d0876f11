#include "learning/algo/gae.h"

#include <array>

#include <gtest/gtest.h>

namespace cosearch::learning {
namespace {

// Five steps, gamma 0.9, lambda 0.8 (gamma*lambda = 0.72): episode A = steps 0-1, ends
// terminated at t = 1; episode B = steps 2-4, truncated at t = 4 with the critic's value of
// its final observation 2.0. next_value[1] = 9 is the final observation's value of a
// terminated episode and must be ignored.
//   t=4: delta = 3 + 0.9*2.0 - 0.6 = 4.2;                A = 4.2
//   t=3: delta = 1 + 0.9*0.6 - 0.4 = 1.14;               A = 1.14 + 0.72*4.2   = 4.164
//   t=2: delta = 0 + 0.9*0.4 - 0.2 = 0.16;               A = 0.16 + 0.72*4.164 = 3.15808
//   t=1: delta = 2 + 0 - 1.0 = 1.0 (terminated);         A = 1.0
//   t=0: delta = 1 + 0.9*1.0 - 0.5 = 1.4;                A = 1.4 + 0.72*1.0    = 2.12
// returns = A + V.
TEST(Gae, HandComputedTrajectoryWithTerminatedAndTruncatedEnds) {
  const std::array<float, 5> reward{1, 2, 0, 1, 3};
  const std::array<float, 5> value{0.5f, 1.0f, 0.2f, 0.4f, 0.6f};
  const std::array<float, 5> next_value{1.0f, 9.0f, 0.4f, 0.6f, 2.0f};
  const std::array<std::uint8_t, 5> terminated{0, 1, 0, 0, 0};
  const std::array<std::uint8_t, 5> truncated{0, 0, 0, 0, 1};
  std::array<float, 5> adv{}, ret{};
  compute_gae(reward, value, next_value, terminated, truncated, 0.9, 0.8, adv, ret);
  EXPECT_NEAR(adv[4], 4.2, 1e-6);
  EXPECT_NEAR(adv[3], 4.164, 1e-6);
  EXPECT_NEAR(adv[2], 3.15808, 1e-6);
  EXPECT_NEAR(adv[1], 1.0, 1e-6);
  EXPECT_NEAR(adv[0], 2.12, 1e-6);
  EXPECT_NEAR(ret[4], 4.8, 1e-6);
  EXPECT_NEAR(ret[0], 2.62, 1e-6);
}

TEST(Gae, TruncationIsNotTreatedAsTermination) {
  // One truncated step: A = r + gamma V(final) - V = 1 + 0.5*4 - 0 = 3; a terminal
  // treatment would give 1.
  const std::array<float, 1> r{1}, v{0}, nv{4};
  const std::array<std::uint8_t, 1> term{0}, trunc{1};
  std::array<float, 1> adv{}, ret{};
  compute_gae(r, v, nv, term, trunc, 0.5, 0.9, adv, ret);
  EXPECT_NEAR(adv[0], 3.0, 1e-6);
}

}  // namespace
}  // namespace cosearch::learning
