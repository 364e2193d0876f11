#include "learning/nn/optim.h"

#include <cmath>

#include <gtest/gtest.h>

#include "learning/nn/value_norm.h"

namespace cosearch::learning {
namespace {

TEST(Adam, FirstStepMovesEachWeightByLrAgainstTheGradientSign) {
  // Step 1: m = 0.1 g, v = 0.001 g^2; mhat = g, vhat = g^2: delta = lr g / (|g| + eps).
  // g = 2, lr = 0.1, eps = 1e-5: delta = 0.1 * 2 / 2.00001 = 0.099999500.
  Param<double> p;
  p.resize(1, 2);
  p.value << 1, 1;
  p.grad << 2, -0.5;
  ParamList<double> list{&p};
  Adam<double> adam(list, AdamConfig{.lr = 0.1});
  adam.step(list);
  EXPECT_NEAR(p.value(0, 0), 1 - 0.1 * 2 / (2 + 1e-5), 1e-12);
  EXPECT_NEAR(p.value(0, 1), 1 + 0.1 * 0.5 / (0.5 + 1e-5), 1e-12);
  EXPECT_EQ(adam.steps(), 1);
}

TEST(Adam, MinimisesAQuadratic) {
  // f(w) = (w - 3)^2 from w = 0 with lr 0.1 for 500 steps ends near 3.
  Param<double> p;
  p.resize(1, 1);
  ParamList<double> list{&p};
  Adam<double> adam(list, AdamConfig{.lr = 0.1});
  for (int i = 0; i < 500; ++i) {
    p.grad(0, 0) = 2 * (p.value(0, 0) - 3);
    adam.step(list);
  }
  EXPECT_NEAR(p.value(0, 0), 3.0, 1e-3);
}

TEST(ClipGradNorm, ScalesTheGlobalNormDownToTheLimit) {
  // Gradients (3, 4) and (12): global norm 13; clip at 6.5 halves them (up to the 1e-6).
  Param<double> a, b;
  a.resize(1, 2);
  b.resize(1, 1);
  a.grad << 3, 4;
  b.grad << 12;
  ParamList<double> list{&a, &b};
  EXPECT_DOUBLE_EQ(clip_grad_norm(list, 6.5), 13.0);
  EXPECT_NEAR(grad_norm(list), 6.5, 1e-6);
  EXPECT_NEAR(a.grad(0, 0), 1.5, 1e-6);
  // Below the limit nothing changes.
  EXPECT_NEAR(clip_grad_norm(list, 100.0), 6.5, 1e-6);
  EXPECT_NEAR(a.grad(0, 0), 1.5, 1e-6);
}

TEST(ValueNorm, DebiasedStatisticsOfOneBatchAreItsMeanAndVariance) {
  // One batch {1, 3}: debiased mean 2, mean square 5, var 5 - 4 = 1.
  ValueNorm vn;
  vn.update(std::vector<double>{1.0, 3.0});
  EXPECT_NEAR(vn.mean(), 2.0, 1e-9);
  EXPECT_NEAR(vn.var(), 1.0, 1e-6);
  EXPECT_NEAR(vn.normalize(3.0), 1.0, 1e-6);
  EXPECT_NEAR(vn.denormalize(vn.normalize(7.5)), 7.5, 1e-12);
}

TEST(ValueNorm, VarianceIsClampedAtOneHundredth) {
  ValueNorm vn;
  vn.update(std::vector<double>{5.0, 5.0});
  EXPECT_DOUBLE_EQ(vn.var(), 1e-2);
}

}  // namespace
}  // namespace cosearch::learning
