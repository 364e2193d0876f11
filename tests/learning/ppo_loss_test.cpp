#include "learning/algo/ppo_loss.h"

#include <cmath>

#include <gtest/gtest.h>

namespace cosearch::learning {
namespace {

// Central difference of f at x.
template <class F>
double numeric(F f, double x, double h = 1e-6) {
  return (f(x + h) - f(x - h)) / (2 * h);
}

TEST(ClippedSurrogate, HandValuesInsideAndOutsideTheClip) {
  double d = 0;
  // rho = e^0.1 = 1.10517 inside [0.8, 1.2], A = 2: L = -2.21034, dL/dlogp = -2.21034.
  EXPECT_NEAR(clipped_surrogate_loss(0.1, 0.0, 2.0, 0.2, &d), -2 * std::exp(0.1), 1e-12);
  EXPECT_NEAR(d, -2 * std::exp(0.1), 1e-12);
  // rho = e^0.5 = 1.6487 > 1.2 with A > 0: L = -1.2 A, flat in logp.
  EXPECT_NEAR(clipped_surrogate_loss(0.5, 0.0, 2.0, 0.2, &d), -2.4, 1e-12);
  EXPECT_EQ(d, 0.0);
  // rho = 1.6487 > 1.2 with A < 0: min picks the unclipped rho A (pessimistic), not flat.
  EXPECT_NEAR(clipped_surrogate_loss(0.5, 0.0, -1.0, 0.2, &d), std::exp(0.5), 1e-12);
  EXPECT_NEAR(d, std::exp(0.5), 1e-12);
}

TEST(ClippedSurrogate, GradientMatchesFiniteDifferencesAwayFromTheKinks) {
  for (double lp : {-1.3, -0.05, 0.02, 0.15, 0.6}) {
    for (double adv : {-1.7, 0.4, 2.5}) {
      double d = 0;
      clipped_surrogate_loss(lp, 0.0, adv, 0.2, &d);
      auto f = [&](double x) {
        double unused = 0;
        return clipped_surrogate_loss(x, 0.0, adv, 0.2, &unused);
      };
      EXPECT_NEAR(d, numeric(f, lp), 1e-6) << lp << " " << adv;
    }
  }
}

TEST(ClippedValueLoss, HandValuesAndFiniteDifferences) {
  double d = 0;
  // v = 1.5, old 1.0, target 3: v_c = 1.2; huber_10(1.5) = 1.125 < huber_10(1.8) = 1.62, so the
  // clipped branch is taken, and v - old = 0.5 > 0.2 makes it flat in v.
  EXPECT_NEAR(clipped_value_loss(1.5, 1.0, 3.0, 0.2, 10.0, true, &d), 1.62, 1e-12);
  EXPECT_EQ(d, 0.0);
  // Beyond the Huber threshold: e = 20 -> 10 (20 - 5) = 150, slope -10.
  EXPECT_NEAR(clipped_value_loss(0.0, 0.0, 20.0, 0.2, 10.0, false, &d), 150.0, 1e-12);
  EXPECT_NEAR(d, -10.0, 1e-12);
  for (double v : {-0.7, 0.95, 1.1, 1.5, 4.0}) {
    for (double target : {-2.0, 1.05, 3.0, 30.0}) {
      for (bool clip : {false, true}) {
        clipped_value_loss(v, 1.0, target, 0.2, 10.0, clip, &d);
        auto f = [&](double x) {
          double unused = 0;
          return clipped_value_loss(x, 1.0, target, 0.2, 10.0, clip, &unused);
        };
        EXPECT_NEAR(d, numeric(f, v), 1e-5) << v << " " << target << " " << clip;
      }
    }
  }
}

}  // namespace
}  // namespace cosearch::learning
