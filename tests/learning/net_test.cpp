#include "learning/nn/net.h"

#include <gtest/gtest.h>

#include "tests/learning/grad_check.h"

namespace cosearch::learning {
namespace {

using testing::max_grad_error;
using testing::random_matrix;

// Checks every parameter and the input of `net` against finite differences of
// L = sum(R .* net(x)).
void check_net(Net<double>& net, Eigen::Index batch, std::uint64_t seed) {
  Rng rng{seed};
  net.init(rng);
  // Random biases and LayerNorm gains too, so that no gradient is trivially zero.
  for (Param<double>* p : net.params()) {
    if (p->value.rows() == 1) p->value = random_matrix(1, p->value.cols(), rng, 0.5);
  }
  MatrixD x = random_matrix(batch, net.spec().input_dim, rng);
  const MatrixD r = random_matrix(batch, net.spec().output_dim, rng);
  Net<double>::Cache cache;
  net.forward(x, cache);
  MatrixD dx;
  net.backward(x, cache, r, &dx);
  auto loss = [&] {
    Net<double>::Cache c;
    net.forward(x, c);
    return c.out.cwiseProduct(r).sum();
  };
  int i = 0;
  for (Param<double>* p : net.params()) {
    const MatrixD analytic = p->grad;
    EXPECT_LT(max_grad_error(p->value, analytic, loss), 1e-6) << "parameter " << i;
    ++i;
  }
  EXPECT_LT(max_grad_error(x, dx, loss), 1e-6) << "input";
}

TEST(Net, MlpGradientsMatchFiniteDifferences) {
  Net<double> net(NetSpec{.input_dim = 5, .hidden = {7, 6}, .output_dim = 3});
  check_net(net, 4, 10);
}

TEST(Net, TanhLayerNormMlpGradientsMatchFiniteDifferences) {
  Net<double> net(NetSpec{.input_dim = 5,
                          .hidden = {7, 6},
                          .output_dim = 2,
                          .activation = Activation::kTanh,
                          .layer_norm = true});
  check_net(net, 3, 11);
}

TEST(Net, ConvTrunkJoinedWithFlatInputsGradientsMatchFiniteDifferences) {
  // A 4x3 map of 2 channels, two conv layers (3 then 2 channels), plus 3 flat inputs.
  Net<double> net(NetSpec{.input_dim = 4 * 3 * 2 + 3,
                          .map = {.height = 4, .width = 3, .channels = 2},
                          .conv_channels = {3, 2},
                          .hidden = {5},
                          .output_dim = 4});
  check_net(net, 2, 12);
}

TEST(Net, SingleChannelConvTrunkGradientsMatchFiniteDifferences) {
  // The light search shape: a one-channel map, conv 1 -> 4 -> 4 (the gathered products of
  // every pass, the single-channel weight gradient, the fused ReLU gate between convs).
  Net<double> net(NetSpec{.input_dim = 5 * 4 + 2,
                          .map = {.height = 5, .width = 4, .channels = 1},
                          .conv_channels = {4, 4},
                          .hidden = {6},
                          .output_dim = 3});
  check_net(net, 2, 13);
}

TEST(Net, ConstantWeightForwardIsHandComputed) {
  // 2 inputs -> 2 hidden (ReLU) -> 1 output, all weights 1, biases 0:
  // x = (1, -3): hidden = relu(-2, -2) = 0 -> output 0; x = (2, 1): hidden = (3, 3) -> 6.
  Net<double> net(NetSpec{.input_dim = 2, .hidden = {2}, .output_dim = 1});
  const auto params = net.params();  // (weight, bias) per layer
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (i % 2 == 1) {
      params[i]->value.setZero();
    } else {
      params[i]->value.setOnes();
    }
  }
  MatrixD x(2, 2);
  x << 1, -3, 2, 1;
  Net<double>::Cache c;
  net.forward(x, c);
  EXPECT_DOUBLE_EQ(c.out(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(c.out(1, 0), 6.0);
}

TEST(Net, PaperShapesCountTheirParametersAndFlops) {
  // Spectrum actor 16-64-64-16: 16*64+64 + 64*64+64 + 64*16+16 = 1088 + 4160 + 1040 = 6288.
  Net<float> actor(NetSpec{.input_dim = 16, .hidden = {64, 64}, .output_dim = 16});
  EXPECT_EQ(actor.num_parameters(), 6288);
  EXPECT_EQ(actor.forward_macs(), 16 * 64 + 64 * 64 + 64 * 16);
  // Search actor: conv 1->16 and 16->32 on 25x25, join 2 position + 9 heading inputs:
  // first FC in = 25*25*32 + 11 = 20011; MACs 625*16*9 + 625*32*144 + 20011*256 + 256*128
  // + 128*9.
  Net<float> search(NetSpec{.input_dim = 625 + 11,
                            .map = {.height = 25, .width = 25, .channels = 1},
                            .conv_channels = {16, 32},
                            .hidden = {256, 128},
                            .output_dim = 9});
  EXPECT_EQ(search.forward_macs(),
            625LL * 16 * 9 + 625LL * 32 * 144 + 20011LL * 256 + 256 * 128 + 128 * 9);
}

TEST(OrthogonalInit, RowsAreOrthonormalTimesGain) {
  // A wide (3 x 8) weight: W W^T = gain^2 I.
  Rng rng{7};
  MatrixD w(3, 8);
  orthogonal_init(w, 2.0, rng);
  const MatrixD wwt = w * w.transpose();
  EXPECT_LT((wwt - 4.0 * MatrixD::Identity(3, 3)).cwiseAbs().maxCoeff(), 1e-12);
  // A tall (8 x 3) weight: W^T W = gain^2 I.
  MatrixD t(8, 3);
  orthogonal_init(t, 0.01, rng);
  EXPECT_LT((t.transpose() * t - 1e-4 * MatrixD::Identity(3, 3)).cwiseAbs().maxCoeff(), 1e-15);
}

// The float networks run on the register-blocked kernels (learning/nn/gemm.h), the double
// ones (which the finite-difference checks above use) on Eigen: the same network in both
// precisions must agree, in the batched (>= 16 rows) and the single-row paths.
void check_float_matches_double(const NetSpec& spec, Eigen::Index batch, std::uint64_t seed) {
  Net<double> nd(spec);
  Net<float> nf(spec);
  Rng rng{seed};
  nd.init(rng);
  for (Param<double>* p : nd.params()) {
    if (p->value.rows() == 1) p->value = random_matrix(1, p->value.cols(), rng, 0.5);
  }
  {
    auto pd = nd.params();
    auto pf = nf.params();
    for (std::size_t i = 0; i < pd.size(); ++i) pf[i]->value = pd[i]->value.cast<float>();
    for (std::size_t i = 0; i < pd.size(); ++i) pd[i]->value = pf[i]->value.cast<double>();
  }
  const MatrixF xf = random_matrix(batch, spec.input_dim, rng).cast<float>();
  const MatrixD xd = xf.cast<double>();
  const MatrixF rf = random_matrix(batch, spec.output_dim, rng).cast<float>();
  const MatrixD rd = rf.cast<double>();
  Net<double>::Cache cd;
  Net<float>::Cache cf;
  nd.forward(xd, cd);
  nf.forward(xf, cf);
  auto close = [](const MatrixF& f, const MatrixD& d, const char* what) {
    ASSERT_EQ(f.rows(), d.rows());
    ASSERT_EQ(f.cols(), d.cols());
    const double scale = 1.0 + d.cwiseAbs().maxCoeff();
    EXPECT_LT((f.cast<double>() - d).cwiseAbs().maxCoeff(), 1e-4 * scale) << what;
  };
  close(cf.out, cd.out, "output");
  MatrixD dxd;
  MatrixF dxf;
  nd.backward(xd, cd, rd, &dxd);
  nf.backward(xf, cf, rf, &dxf);
  close(dxf, dxd, "input gradient");
  auto pd = nd.params();
  auto pf = nf.params();
  for (std::size_t i = 0; i < pd.size(); ++i) close(pf[i]->grad, pd[i]->grad, "parameter gradient");
}

TEST(Net, FloatKernelsMatchTheDoublePath) {
  const NetSpec mlp{.input_dim = 21, .hidden = {70, 33}, .output_dim = 17};
  const NetSpec conv{.input_dim = 5 * 6 * 2 + 3,
                     .map = {.height = 5, .width = 6, .channels = 2},
                     .conv_channels = {3, 18},
                     .hidden = {40, 9},
                     .output_dim = 1};
  const NetSpec single{.input_dim = 4 * 4 + 2,
                       .map = {.height = 4, .width = 4, .channels = 1},
                       .conv_channels = {16, 32},
                       .hidden = {24},
                       .output_dim = 9};
  // The light search networks (8 then 8 or 16 channels on a one-channel map).
  const NetSpec light{.input_dim = 7 * 6 + 5,
                      .map = {.height = 7, .width = 6, .channels = 1},
                      .conv_channels = {8, 8},
                      .hidden = {12},
                      .output_dim = 9};
  NetSpec light16 = light;
  light16.conv_channels = {8, 16};
  NetSpec tanh_ln = mlp;
  tanh_ln.activation = Activation::kTanh;
  tanh_ln.layer_norm = true;
  for (Eigen::Index batch : {1, 3, 40}) {
    SCOPED_TRACE(batch);
    check_float_matches_double(mlp, batch, 1);
    check_float_matches_double(conv, batch, 2);
    check_float_matches_double(single, batch, 3);
    check_float_matches_double(tanh_ln, batch, 4);
    check_float_matches_double(light, batch, 5);
    check_float_matches_double(light16, batch, 6);
  }
}

}  // namespace
}  // namespace cosearch::learning
