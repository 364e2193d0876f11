#pragma once

#include <vector>

#include "learning/nn/tensor.h"

namespace cosearch::learning {

/// Fully connected layer y = x W^T + b over a batch (one GEMM). W is (out, in), b is (1, out).
template <class T>
class Linear {
 public:
  Linear() = default;
  Linear(int in_features, int out_features);

  int in_features() const { return in_; }
  int out_features() const { return out_; }

  /// y (B, out) = x (B, in) W^T + b, then max(y, 0) when `relu` (a fused ReLU).
  void forward(CRef<T> x, Matrix<T>& y, bool relu = false) const;
  /// Sets weight.grad = dy^T x and bias.grad = column sums of dy; writes dx = dy W when dx
  /// is not null, zeroed where `relu_out` (the ReLU output that x is, if any) is <= 0: the
  /// previous layer's ReLU backward, fused. x is the forward input.
  void backward(CRef<T> x, CRef<T> dy, Matrix<T>* dx, const Matrix<T>* relu_out = nullptr);
  void append_params(ParamList<T>& out) {
    out.push_back(&weight);
    out.push_back(&bias);
  }

  Param<T> weight;
  Param<T> bias;

 private:
  int in_ = 0;
  int out_ = 0;
  mutable Matrix<T> wt_;  // W^T (in, out) for batched products (float kernels), reused
};

/// 3x3 convolution, stride 1, zero padding 1, on maps stored per sample as one row in HWC
/// order (row-major cells, channels innermost): x is (B, H*W*Cin), y is (B, H*W*Cout). The
/// weight is (Cout, 9*Cin) with column index (ky*3 + kx)*Cin + c, as PyTorch's
/// (Cout, Cin, 3, 3) flattened after moving the channel innermost.
///
/// Implemented as an implicit GEMM per sample: the sample is copied once into a zero-bordered
/// (H+2, W+2, Cin) map, and the product reads the im2col matrix where it lies in that map
/// (gemm::Gather) instead of copying it out: nine copies of every input and a 9*Cin-wide
/// workspace saved, at any channel count.
template <class T>
class Conv2d {
 public:
  Conv2d() = default;
  Conv2d(int in_channels, int out_channels, int height, int width);

  int in_channels() const { return cin_; }
  int out_channels() const { return cout_; }
  int height() const { return h_; }
  int width() const { return w_; }

  /// y = conv(x) + b, then max(y, 0) when `relu` (a fused ReLU).
  void forward(CRef<T> x, Matrix<T>& y, bool relu = false) const;
  /// Sets the weight and bias gradients; writes dx when not null (it is skipped for a first
  /// layer, whose input needs no gradient), zeroed where `relu_out` (the ReLU output that x
  /// is, if any) is <= 0: the previous layer's ReLU backward, fused. dy must be contiguous.
  void backward(CRef<T> x, CRef<T> dy, Matrix<T>* dx, const Matrix<T>* relu_out = nullptr);
  void append_params(ParamList<T>& out) {
    out.push_back(&weight);
    out.push_back(&bias);
  }

  Param<T> weight;
  Param<T> bias;

 private:
  /// Copies sample row `src` (H*W*C) into the interior of the bordered map `dst`.
  void pad(const T* src, int channels, Matrix<T>& dst) const;

  int cin_ = 0;
  int cout_ = 0;
  int h_ = 0;
  int w_ = 0;
  // Offsets into a bordered map of Cin (in_) or Cout (out_) channels: of each output row's
  // first window, and of each of the nine taps from a window's corner.
  std::vector<Eigen::Index> row_in_, tap_in_, row_out_, tap_out_;
  // Workspaces, reused between calls: the bordered input (borders stay zero) and output
  // gradient, W^T (9*Cin, Cout), W^T flipped for the input gradient (9*Cout, Cin), the
  // weight gradient transposed, and the 9 taps of each cell of a single-channel input.
  mutable Matrix<T> xpad_;
  Matrix<T> gpad_;
  mutable Matrix<T> wt_;
  Matrix<T> wf_;
  Matrix<T> dwt_;
  Matrix<T> taps_;
};

/// ReLU in place: y = max(y, 0).
template <class T>
void relu_forward(Matrix<T>& y);
/// dx = dy where the ReLU output y > 0, else 0. dy and dx may be the same matrix.
template <class T>
void relu_backward(CRef<T> y, Matrix<T>& d);
/// tanh in place.
template <class T>
void tanh_forward(Matrix<T>& y);
/// d *= (1 - y^2), y the tanh output.
template <class T>
void tanh_backward(CRef<T> y, Matrix<T>& d);

/// Layer normalisation over the features of each row: y = gamma * (x - mean) / sqrt(var + eps)
/// + beta, var the biased variance (Ba, Kiros, Hinton 2016; PyTorch nn.LayerNorm).
template <class T>
class LayerNorm {
 public:
  LayerNorm() = default;
  explicit LayerNorm(int features, double eps = 1e-5);

  /// What backward needs from forward: the normalised input and 1/std per row.
  struct State {
    Matrix<T> xhat;
    Eigen::Matrix<T, Eigen::Dynamic, 1> rstd;
  };
  void forward(CRef<T> x, Matrix<T>& y, State& state) const;
  /// dx from dy; sets gamma.grad and beta.grad. `state` comes from the forward pass.
  void backward(CRef<T> dy, const State& state, Matrix<T>& dx);
  void append_params(ParamList<T>& out) {
    out.push_back(&gamma);
    out.push_back(&beta);
  }

  Param<T> gamma;
  Param<T> beta;

 private:
  int n_ = 0;
  double eps_ = 1e-5;
};

/// y (rows, b.cols()) = b repeated in every row (the bias start of a layer's output).
template <class T>
void broadcast_rows(const Matrix<T>& b, Eigen::Index rows, Matrix<T>& y) {
  y.resize(rows, b.cols());
  for (Eigen::Index r = 0; r < rows; ++r) y.row(r) = b.row(0);
}

/// out (1, g.cols()) [+]= the column sums of g (a bias gradient), summed by rows:
/// contiguous vector adds, where Eigen's colwise() reduction walks a row-major g by columns.
template <class T>
void add_column_sums(CRef<T> g, Matrix<T>& out, bool accumulate);

/// Concatenates the columns of a and b: out = [a | b] (Concat; the inverse is a column block).
template <class T>
void concat_columns(CRef<T> a, CRef<T> b, Matrix<T>& out);

}  // namespace cosearch::learning
