#include "learning/nn/categorical.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/learning/grad_check.h"

namespace cosearch::learning {
namespace {

using testing::max_grad_error;
using testing::random_matrix;

TEST(MaskedCategorical, LogSoftmaxRenormalisesOverAllowedActions) {
  // logits (0, ln 3, 5), third action masked: p = (1/4, 3/4, 0), H = -(1/4 ln 1/4 + 3/4 ln 3/4)
  // = 0.562335.
  MatrixD logits(1, 3);
  logits << 0, std::log(3.0), 5;
  MaskMatrix mask(1, 3);
  mask << 1, 1, 0;
  MatrixD logp;
  masked_log_softmax<double>(logits, mask, logp);
  EXPECT_NEAR(std::exp(logp(0, 0)), 0.25, 1e-15);
  EXPECT_NEAR(std::exp(logp(0, 1)), 0.75, 1e-15);
  EXPECT_LT(logp(0, 2), -1e29);  // kMaskedLogit: p = exp(logp) is exactly 0
  EXPECT_EQ(std::exp(logp(0, 2)), 0.0);
  Eigen::VectorXd h;
  masked_entropy<double>(logp, mask, h);
  EXPECT_NEAR(h(0), -(0.25 * std::log(0.25) + 0.75 * std::log(0.75)), 1e-15);
  EXPECT_NEAR(h(0), 0.562335, 1e-6);
}

TEST(MaskedCategorical, NeverSamplesAMaskedActionInAMillionDraws) {
  // 9 actions (the search task's headings), 4 forbidden, the forbidden ones given the
  // largest logits; the allowed ones are drawn at their renormalised frequencies.
  MatrixF logits(1, 9);
  logits << 9, 0, 9, 1, 9, 2, 9, 0, 9;
  MaskMatrix mask(1, 9);
  mask << 0, 1, 0, 1, 0, 1, 0, 1, 0;
  MatrixF logp;
  masked_log_softmax<float>(logits, mask, logp);
  Rng rng{42};
  std::array<int, 9> count{};
  constexpr int kDraws = 1'000'000;
  for (int i = 0; i < kDraws; ++i) ++count[static_cast<std::size_t>(sample_masked<float>(logp, mask, 0, rng))];
  for (int a : {0, 2, 4, 6, 8}) EXPECT_EQ(count[static_cast<std::size_t>(a)], 0) << a;
  // p(5) = e^2 / (1 + e + e^2 + 1) = 0.6439; binomial sd over 1e6 draws ~ 0.0005.
  const double z = 2 + std::exp(1.0) + std::exp(2.0);
  EXPECT_NEAR(count[5] / double(kDraws), std::exp(2.0) / z, 0.003);
  EXPECT_NEAR(count[1] / double(kDraws), 1.0 / z, 0.003);
}

TEST(MaskedCategorical, ArgmaxIgnoresMaskedActions) {
  MatrixF logits(1, 4);
  logits << 3, 1, 2, 0;
  MaskMatrix mask(1, 4);
  mask << 0, 1, 1, 1;
  EXPECT_EQ(argmax_masked<float>(logits, mask, 0), 2);
}

TEST(MaskedCategorical, LogProbAndEntropyGradientsMatchFiniteDifferences) {
  // L = sum_b c_logp(b) log p(a_b) + c_ent(b) H_b with a random mask (one masked per row).
  Rng rng{3};
  MatrixD logits = random_matrix(4, 5, rng);
  MaskMatrix mask = MaskMatrix::Ones(4, 5);
  for (int b = 0; b < 4; ++b) mask(b, (b + 1) % 5) = 0;
  Eigen::VectorXi actions(4);
  actions << 0, 3, 2, 1;  // each allowed (row b masks action (b + 1) % 5)
  const Eigen::VectorXd c_logp = random_matrix(4, 1, rng);
  const Eigen::VectorXd c_ent = random_matrix(4, 1, rng);
  auto loss = [&] {
    MatrixD lp;
    masked_log_softmax<double>(logits, mask, lp);
    Eigen::VectorXd h;
    masked_entropy<double>(lp, mask, h);
    double l = 0;
    for (int b = 0; b < 4; ++b) l += c_logp(b) * lp(b, actions(b)) + c_ent(b) * h(b);
    return l;
  };
  MatrixD logp, d;
  masked_log_softmax<double>(logits, mask, logp);
  masked_categorical_backward<double>(logp, mask, actions, c_logp, c_ent, d);
  EXPECT_LT(max_grad_error(logits, d, loss), 1e-7);
  EXPECT_EQ(d(0, 1), 0.0);  // a masked logit gets no gradient
}

}  // namespace
}  // namespace cosearch::learning
