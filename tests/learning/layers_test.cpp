#include "learning/nn/layers.h"

#include <string>

#include <gtest/gtest.h>

#include "tests/learning/grad_check.h"

namespace cosearch::learning {
namespace {

using testing::max_grad_error;
using testing::random_matrix;

constexpr double kTol = 1e-6;

// L = sum(R .* y): dL/dy = R, so backward(dy = R) must match finite differences of L.
double weighted_sum(const MatrixD& y, const MatrixD& r) { return y.cwiseProduct(r).sum(); }

// A layer's forward on x, its backward from dy = R, then its weight, bias and input
// gradients against finite differences of L. Returns the input gradient.
template <class Layer>
MatrixD expect_gradients_match_finite_differences(Layer& layer, MatrixD& x, const MatrixD& r) {
  MatrixD y, dx;
  layer.forward(x, y);
  layer.backward(x, r, &dx);
  auto loss = [&] {
    MatrixD out;
    layer.forward(x, out);
    return weighted_sum(out, r);
  };
  EXPECT_LT(max_grad_error(layer.weight.value, layer.weight.grad, loss), kTol);
  EXPECT_LT(max_grad_error(layer.bias.value, layer.bias.grad, loss), kTol);
  EXPECT_LT(max_grad_error(x, dx, loss), kTol);
  return dx;
}

TEST(Linear, ConstantWeightForwardIsHandComputed) {
  // W = all 0.5 (2 outputs, 3 inputs), b = (1, -1), x = (1, 2, 3):
  // y = 0.5 * 6 + b = (4, 2).
  Linear<double> fc(3, 2);
  fc.weight.value.setConstant(0.5);
  fc.bias.value << 1, -1;
  MatrixD x(1, 3);
  x << 1, 2, 3;
  MatrixD y;
  fc.forward(x, y);
  EXPECT_DOUBLE_EQ(y(0, 0), 4.0);
  EXPECT_DOUBLE_EQ(y(0, 1), 2.0);
}

TEST(Linear, GradientsMatchFiniteDifferences) {
  Rng rng{1};
  Linear<double> fc(5, 4);
  fc.weight.value = random_matrix(4, 5, rng);
  fc.bias.value = random_matrix(1, 4, rng);
  MatrixD x = random_matrix(3, 5, rng);
  const MatrixD r = random_matrix(3, 4, rng);
  expect_gradients_match_finite_differences(fc, x, r);
}

TEST(Conv2d, ConstantWeightForwardCountsNeighbours) {
  // All weights 1, bias 0, one channel, a 3x3 map of ones: each output is the number of
  // in-map cells of its 3x3 neighbourhood: corners 4, edges 6, centre 9.
  Conv2d<double> conv(1, 1, 3, 3);
  conv.weight.value.setOnes();
  MatrixD x = MatrixD::Ones(1, 9);
  MatrixD y;
  conv.forward(x, y);
  EXPECT_DOUBLE_EQ(y(0, 0), 4.0);
  EXPECT_DOUBLE_EQ(y(0, 1), 6.0);
  EXPECT_DOUBLE_EQ(y(0, 4), 9.0);
  EXPECT_DOUBLE_EQ(y(0, 8), 4.0);
}

TEST(Conv2d, ChannelsAreInnermostAndWeightsIndexKernelThenChannel) {
  // 2 input channels on a 1x2 map, x = [(1, 10), (2, 20)] (cell-major, channel innermost).
  // One output channel whose only nonzero weight is the centre tap (ky=1, kx=1) of channel 1:
  // column (1*3+1)*2 + 1 = 9. Output = channel 1 of the same cell: (10, 20).
  Conv2d<double> conv(2, 1, 1, 2);
  conv.weight.value.setZero();
  conv.weight.value(0, 9) = 1.0;
  MatrixD x(1, 4);
  x << 1, 10, 2, 20;
  MatrixD y;
  conv.forward(x, y);
  EXPECT_DOUBLE_EQ(y(0, 0), 10.0);
  EXPECT_DOUBLE_EQ(y(0, 1), 20.0);
}

TEST(Conv2d, GradientsMatchFiniteDifferences) {
  Rng rng{2};
  Conv2d<double> conv(3, 4, 5, 4);  // non-square map, several channels both sides
  conv.weight.value = random_matrix(4, 27, rng);
  conv.bias.value = random_matrix(1, 4, rng);
  MatrixD x = random_matrix(2, 5 * 4 * 3, rng);
  const MatrixD r = random_matrix(2, 5 * 4 * 4, rng);
  expect_gradients_match_finite_differences(conv, x, r);
}

TEST(Conv2d, BatchedForwardEqualsPerSampleBitForBit) {
  // Each sample is one gathered product of its own: the batch changes no sum's order.
  Rng rng{3};
  Conv2d<float> conv(16, 8, 25, 25);
  conv.weight.value = random_matrix(8, 144, rng).cast<float>();
  MatrixF x = random_matrix(5, 25 * 25 * 16, rng).cast<float>();
  MatrixF y;
  conv.forward(x, y);
  for (Eigen::Index b = 0; b < x.rows(); ++b) {
    MatrixF yb;
    conv.forward(x.row(b), yb);
    EXPECT_EQ(yb, y.row(b)) << "sample " << b;
  }
}

TEST(Conv2d, SingleChannelGradientsMatchFiniteDifferences) {
  // One input channel takes its own weight-gradient path (the nine taps of each cell
  // copied out), and the fused ReLU gate of the input gradient must zero exactly the cells
  // where relu_out <= 0.
  Rng rng{6};
  Conv2d<double> conv(1, 5, 6, 7);
  conv.weight.value = random_matrix(5, 9, rng);
  conv.bias.value = random_matrix(1, 5, rng);
  MatrixD x = random_matrix(3, 42, rng);
  const MatrixD r = random_matrix(3, 42 * 5, rng);
  const MatrixD dx = expect_gradients_match_finite_differences(conv, x, r);
  MatrixD gated;
  const MatrixD relu_out = random_matrix(3, 42, rng);
  conv.backward(x, r, &gated, &relu_out);
  int zeroed = 0;
  for (Eigen::Index i = 0; i < dx.size(); ++i) {
    const bool on = relu_out.data()[i] > 0;
    EXPECT_EQ(gated.data()[i], on ? dx.data()[i] : 0.0) << i;
    zeroed += on ? 0 : 1;
  }
  EXPECT_GT(zeroed, 30);  // about half of the 126 cells
}

// The float layer (AVX-512 gathered kernels, or Eigen) against the double one (plain loops
// over the same gather), at the channel counts of the paper's and the light search nets.
TEST(Conv2d, FloatKernelsMatchTheDoubleLoopsAtSmallChannelCounts) {
  struct Case {
    int cin, cout;
  };
  for (const Case c : {Case{1, 8}, Case{1, 16}, Case{8, 8}, Case{8, 16}, Case{16, 32}}) {
    SCOPED_TRACE(std::to_string(c.cin) + " -> " + std::to_string(c.cout));
    Rng rng{static_cast<std::uint64_t>(100 + c.cin * 64 + c.cout)};
    Conv2d<double> cd(c.cin, c.cout, 25, 25);
    Conv2d<float> cf(c.cin, c.cout, 25, 25);
    cf.weight.value = random_matrix(c.cout, 9 * c.cin, rng).cast<float>();
    cf.bias.value = random_matrix(1, c.cout, rng).cast<float>();
    cd.weight.value = cf.weight.value.cast<double>();
    cd.bias.value = cf.bias.value.cast<double>();
    const MatrixF xf = random_matrix(3, 625 * c.cin, rng).cast<float>();
    const MatrixF rf = random_matrix(3, 625 * c.cout, rng).cast<float>();
    const MatrixF gate = random_matrix(3, 625 * c.cin, rng).cast<float>();
    const MatrixD xd = xf.cast<double>(), rd = rf.cast<double>(), gd = gate.cast<double>();
    MatrixF yf, dxf;
    MatrixD yd, dxd;
    cf.forward(xf, yf, /*relu=*/true);
    cd.forward(xd, yd, /*relu=*/true);
    cf.backward(xf, rf, &dxf, &gate);
    cd.backward(xd, rd, &dxd, &gd);
    auto close = [](const MatrixF& f, const MatrixD& d, const char* what) {
      ASSERT_EQ(f.rows(), d.rows());
      ASSERT_EQ(f.cols(), d.cols());
      const double scale = 1.0 + d.cwiseAbs().maxCoeff();
      EXPECT_LT((f.cast<double>() - d).cwiseAbs().maxCoeff(), 1e-5 * scale) << what;
    };
    close(yf, yd, "output");
    close(dxf, dxd, "input gradient");
    close(cf.weight.grad, cd.weight.grad, "weight gradient");
    close(cf.bias.grad, cd.bias.grad, "bias gradient");
    EXPECT_GT((yd.array() == 0).count(), yd.size() / 4);  // the ReLU did cut
  }
}

TEST(Activations, ReluAndTanhGradientsMatchFiniteDifferences) {
  Rng rng{4};
  MatrixD x = random_matrix(3, 6, rng);
  const MatrixD r = random_matrix(3, 6, rng);
  for (int kind = 0; kind < 2; ++kind) {
    auto fwd = [&](MatrixD v) {
      if (kind == 0) {
        relu_forward(v);
      } else {
        tanh_forward(v);
      }
      return v;
    };
    MatrixD y = fwd(x);
    MatrixD d = r;
    if (kind == 0) {
      relu_backward<double>(y, d);
    } else {
      tanh_backward<double>(y, d);
    }
    EXPECT_LT(max_grad_error(x, d, [&] { return weighted_sum(fwd(x), r); }), kTol) << kind;
  }
}

TEST(LayerNorm, NormalisesEachRowToZeroMeanUnitVariance) {
  // x = (1, 2, 3): mean 2, biased var 2/3, y = (x - 2) / sqrt(2/3 + 1e-5).
  LayerNorm<double> ln(3);
  MatrixD x(1, 3);
  x << 1, 2, 3;
  MatrixD y;
  LayerNorm<double>::State st;
  ln.forward(x, y, st);
  EXPECT_NEAR(y(0, 0), -1.0 / std::sqrt(2.0 / 3.0 + 1e-5), 1e-12);
  EXPECT_NEAR(y(0, 1), 0.0, 1e-12);
}

TEST(LayerNorm, GradientsMatchFiniteDifferences) {
  Rng rng{5};
  LayerNorm<double> ln(6);
  ln.gamma.value = random_matrix(1, 6, rng);
  ln.beta.value = random_matrix(1, 6, rng);
  MatrixD x = random_matrix(4, 6, rng);
  const MatrixD r = random_matrix(4, 6, rng);
  MatrixD y, dx;
  LayerNorm<double>::State st;
  ln.forward(x, y, st);
  ln.backward(r, st, dx);
  auto loss = [&] {
    MatrixD out;
    LayerNorm<double>::State s;
    ln.forward(x, out, s);
    return weighted_sum(out, r);
  };
  EXPECT_LT(max_grad_error(ln.gamma.value, ln.gamma.grad, loss), kTol);
  EXPECT_LT(max_grad_error(ln.beta.value, ln.beta.grad, loss), kTol);
  EXPECT_LT(max_grad_error(x, dx, loss), kTol);
}

TEST(ConcatColumns, JoinsSideBySide) {
  MatrixD a(2, 1), b(2, 2), out;
  a << 1, 2;
  b << 3, 4, 5, 6;
  concat_columns<double>(a, b, out);
  EXPECT_EQ(out.cols(), 3);
  EXPECT_DOUBLE_EQ(out(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(out(1, 2), 6.0);
}

}  // namespace
}  // namespace cosearch::learning

namespace cosearch::learning {
namespace {

TEST(Conv2d, SingleChannelPathMatchesTheGatheredPath) {
  // One input channel takes its own weight-gradient path (the taps of each cell copied
  // out); the same layer with a second, all-zero input channel reads them in place from
  // the bordered map: same numbers.
  Rng rng{8};
  Conv2d<double> direct(1, 5, 6, 7), gemm(2, 5, 6, 7);
  direct.weight.value = testing::random_matrix(5, 9, rng);
  direct.bias.value = testing::random_matrix(1, 5, rng);
  gemm.weight.value.setZero();
  for (int k = 0; k < 9; ++k) gemm.weight.value.col(2 * k) = direct.weight.value.col(k);
  gemm.bias.value = direct.bias.value;
  const MatrixD x1 = testing::random_matrix(3, 42, rng);
  MatrixD x2 = MatrixD::Zero(3, 84);
  for (int c = 0; c < 42; ++c) x2.col(2 * c) = x1.col(c);
  MatrixD y1, y2;
  direct.forward(x1, y1);
  gemm.forward(x2, y2);
  EXPECT_LT((y1 - y2).cwiseAbs().maxCoeff(), 1e-12);
  const MatrixD dy = testing::random_matrix(3, 42 * 5, rng);
  direct.backward(x1, dy, nullptr);
  gemm.backward(x2, dy, nullptr);
  for (int k = 0; k < 9; ++k) {
    EXPECT_LT((direct.weight.grad.col(k) - gemm.weight.grad.col(2 * k)).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_LT((direct.bias.grad - gemm.bias.grad).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace cosearch::learning
