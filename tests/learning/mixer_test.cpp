#include "learning/algo/mixer.h"

#include <gtest/gtest.h>

#include "tests/learning/grad_check.h"

namespace cosearch::learning {
namespace {

using testing::max_grad_error;
using testing::random_matrix;

TEST(Mixer, GradientsMatchFiniteDifferences) {
  // L = sum_b R_b Q_tot(q_b, s_b) for 3 agents, state width 4, embed 5, hypernet 6.
  Rng rng{21};
  Mixer<double> mixer(3, 4, 5, 6);
  mixer.init(rng);
  for (Param<double>* p : mixer.params()) {
    if (p->value.rows() == 1) p->value = random_matrix(1, p->value.cols(), rng, 0.3);
  }
  MatrixD q = random_matrix(7, 3, rng);
  MatrixD s = random_matrix(7, 4, rng);
  const MatrixD r = random_matrix(7, 1, rng).cwiseAbs();  // R > 0 for the sign check below
  Mixer<double>::Cache c;
  MatrixD qtot, dq;
  mixer.forward(q, s, c, qtot);
  mixer.backward(q, s, c, r, dq);
  auto loss = [&] {
    Mixer<double>::Cache c2;
    MatrixD out;
    mixer.forward(q, s, c2, out);
    return out.cwiseProduct(r).sum();
  };
  int i = 0;
  for (Param<double>* p : mixer.params()) {
    const MatrixD analytic = p->grad;
    EXPECT_LT(max_grad_error(p->value, analytic, loss), 1e-6) << "parameter " << i++;
  }
  EXPECT_LT(max_grad_error(q, dq, loss), 1e-6);
  EXPECT_GE(dq.minCoeff(), 0.0);  // monotonic: dL/dq_i = R dQ_tot/dq_i >= 0
}

TEST(Mixer, IsMonotonicInEveryAgentsValue) {
  Rng rng{22};
  Mixer<double> mixer(2, 3);
  mixer.init(rng);
  MatrixD s = random_matrix(1, 3, rng);
  MatrixD q(1, 2), out_lo, out_hi;
  Mixer<double>::Cache c;
  for (int trial = 0; trial < 50; ++trial) {
    q = random_matrix(1, 2, rng, 3.0);
    mixer.forward(q, s, c, out_lo);
    q(0, trial % 2) += 0.5;
    mixer.forward(q, s, c, out_hi);
    EXPECT_GE(out_hi(0, 0), out_lo(0, 0));
  }
}

}  // namespace
}  // namespace cosearch::learning
