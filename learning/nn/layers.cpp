#include "learning/nn/layers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "core/assert.h"
#include "learning/nn/gemm.h"

namespace cosearch::learning {

// ---- Linear ------------------------------------------------------------------------------

template <class T>
Linear<T>::Linear(int in_features, int out_features) : in_{in_features}, out_{out_features} {
  COSEARCH_ASSERT(in_features > 0 && out_features > 0, "Linear: sizes must be > 0");
  weight.resize(out_, in_);
  bias.resize(1, out_);
}

namespace {

constexpr bool kFloatKernels = true;
template <class T>
constexpr bool fast = std::is_same_v<T, float> && kFloatKernels;

// Batches of at least this many rows take W^T (copied once per call) through the
// broadcast kernel; smaller ones (a rollout step) take Eigen's matrix-vector products...
constexpr Eigen::Index kTransposeRows = 16;
// ... as long as the copy is small next to the product (spectrum and hidden layers: yes).
// Wider layers (after the convolutions) take the row dot-product kernel at any batch: it
// reads W once, as it lies.
constexpr Eigen::Index kTransposeMaxWeights = Eigen::Index{1} << 16;

}  // namespace

template <class T>
void Linear<T>::forward(CRef<T> x, Matrix<T>& y, bool relu) const {
  COSEARCH_ASSERT(x.cols() == in_, "Linear::forward: input width");
  const Eigen::Index rows = x.rows();
  if constexpr (fast<T>) {
    const bool small = weight.value.size() <= kTransposeMaxWeights;
    if (!small || (out_ > 1 && rows >= kTransposeRows)) {
      y.resize(rows, out_);
      const gemm::Epilogue e{.bias = bias.value.data(), .relu = relu};
      if (small) {
        wt_.resize(in_, out_);
        wt_.noalias() = weight.value.transpose();
        gemm::nn(rows, out_, in_, x.data(), x.outerStride(), 1, wt_.data(), out_, y.data(),
                 out_, e);
      } else {
        gemm::nt(rows, out_, in_, x.data(), x.outerStride(), weight.value.data(), in_,
                 y.data(), out_, e);
      }
      return;
    }
  }
  // Eigen (double; few rows of a small layer; a single output, the critic's head). Start
  // from the bias and accumulate: saves the zero fill of `y = x W^T`.
  broadcast_rows(bias.value, rows, y);
  y.noalias() += x * weight.value.transpose();
  if (relu) relu_forward(y);
}

template <class T>
void Linear<T>::backward(CRef<T> x, CRef<T> dy, Matrix<T>* dx, const Matrix<T>* relu_out) {
  // y = x W^T + b  =>  dL/dW = dy^T x, dL/db = 1^T dy, dL/dx = dy W.
  add_column_sums<T>(dy, bias.grad, false);
  if constexpr (fast<T>) {
    const Eigen::Index rows = x.rows();
    gemm::nn(out_, in_, rows, dy.data(), 1, dy.outerStride(), x.data(), x.outerStride(),
             weight.grad.data(), in_);
    if (dx != nullptr) {
      dx->resize(rows, in_);
      gemm::Epilogue e;
      if (relu_out != nullptr) {
        COSEARCH_ASSERT(relu_out->rows() == rows && relu_out->cols() == in_,
                        "Linear::backward: relu_out shape");
        e.gate = relu_out->data();
        e.ldg = in_;
      }
      gemm::nn(rows, in_, out_, dy.data(), dy.outerStride(), 1, weight.value.data(), in_,
               dx->data(), in_, e);
    }
  } else {
    weight.grad.noalias() = dy.transpose() * x;
    if (dx != nullptr) {
      dx->resize(x.rows(), in_);
      dx->noalias() = dy * weight.value;
      if (relu_out != nullptr) relu_backward<T>(*relu_out, *dx);
    }
  }
}

// ---- Conv2d ------------------------------------------------------------------------------

namespace {

// The epilogue of a gathered product, in the layer's scalar type (see gemm::Epilogue).
template <class T>
struct Finish {
  bool accumulate = false;
  const T* bias = nullptr;
  bool relu = false;
  const T* gate = nullptr;
  Eigen::Index ldg = 0;
};

// C (m x n) = A B with A gathered as g says (gemm::nn_gather): the float kernels, or for
// double (the gradient checks) the same sums as plain loops.
template <class T>
void gathered_product(Eigen::Index m, Eigen::Index n, Eigen::Index k, const T* a,
                      const gemm::Gather& g, const T* b, Eigen::Index ldb, T* c, Eigen::Index ldc,
                      const Finish<T>& f) {
  if constexpr (fast<T>) {
    gemm::nn_gather(
        m, n, k, a, g, b, ldb, c, ldc,
        {.accumulate = f.accumulate, .bias = f.bias, .relu = f.relu, .gate = f.gate, .ldg = f.ldg});
  } else {
    for (Eigen::Index i = 0; i < m; ++i) {
      const T* ai = a + g.row_off[i / g.rows] + (i % g.rows) * g.ras;
      for (Eigen::Index j = 0; j < n; ++j) {
        T s{0};
        for (Eigen::Index q = 0; q < k; ++q) {
          s += ai[g.k_off[q / g.len] + (q % g.len) * g.cas] * b[q * ldb + j];
        }
        T& out = c[i * ldc + j];
        if (f.accumulate) s += out;
        if (f.bias != nullptr) s += f.bias[j];
        if (f.relu) s = std::max(s, T{0});
        if (f.gate != nullptr && !(f.gate[i * f.ldg + j] > T{0})) s = T{0};
        out = s;
      }
    }
  }
}

}  // namespace

template <class T>
Conv2d<T>::Conv2d(int in_channels, int out_channels, int height, int width)
    : cin_{in_channels}, cout_{out_channels}, h_{height}, w_{width} {
  COSEARCH_ASSERT(cin_ > 0 && cout_ > 0 && h_ > 0 && w_ > 0, "Conv2d: sizes > 0");
  weight.resize(cout_, 9 * cin_);
  bias.resize(1, cout_);
  // In a bordered map of C channels, output cell (y, x) reads window rows y..y+2 and
  // columns x..x+2: window corner (y*(W+2) + x)*C, tap (ky, kx) at (ky*(W+2) + kx)*C more.
  const Eigen::Index pw = w_ + 2;
  for (int yy = 0; yy < h_; ++yy) {
    row_in_.push_back(yy * pw * cin_);
    row_out_.push_back(yy * pw * cout_);
  }
  for (int t = 0; t < 9; ++t) {
    tap_in_.push_back((t / 3 * pw + t % 3) * cin_);
    tap_out_.push_back((t / 3 * pw + t % 3) * cout_);
  }
  xpad_.setZero(1, (h_ + 2) * pw * cin_);
  gpad_.setZero(1, (h_ + 2) * pw * cout_);
}

template <class T>
void Conv2d<T>::pad(const T* src, int channels, Matrix<T>& dst) const {
  const Eigen::Index line = Eigen::Index{w_} * channels;
  const Eigen::Index pline = (Eigen::Index{w_} + 2) * channels;
  T* d = dst.data() + pline + channels;
  for (int yy = 0; yy < h_; ++yy) std::copy_n(src + yy * line, line, d + yy * pline);
}

template <class T>
void Conv2d<T>::forward(CRef<T> x, Matrix<T>& y, bool relu) const {
  // Per sample: y (H*W, Cout) = A W^T + b, A the im2col matrix gathered from the bordered
  // map (row = output cell, k = (tap, input channel)), one block of rows per output row.
  COSEARCH_ASSERT(x.cols() == Eigen::Index{h_} * w_ * cin_, "Conv2d: input width");
  const Eigen::Index hw = Eigen::Index{h_} * w_;
  y.resize(x.rows(), hw * cout_);
  wt_.resize(9 * cin_, cout_);
  wt_.noalias() = weight.value.transpose();
  const gemm::Gather g{.rows = w_,
                       .row_off = row_in_.data(),
                       .len = cin_,
                       .k_off = tap_in_.data(),
                       .ras = cin_,
                       .cas = 1};
  for (Eigen::Index b = 0; b < x.rows(); ++b) {
    pad(x.row(b).data(), cin_, xpad_);
    gathered_product<T>(hw, cout_, 9 * cin_, xpad_.data(), g, wt_.data(), cout_, y.row(b).data(),
                        cout_, {.bias = bias.value.data(), .relu = relu});
  }
}

template <class T>
void Conv2d<T>::backward(CRef<T> x, CRef<T> dy, Matrix<T>* dx, const Matrix<T>* relu_out) {
  // With Y = A W^T + b per sample (A gathered from the bordered x, see forward):
  //   dW^T += A^T dY: row (tap, c) of A^T is the bordered x shifted by the tap, read along
  //     the cells (k) one output row at a time;
  //   db = 1^T dY;
  //   dx = the adjoint of the gather: input cell q takes tap (ky, kx) of output cell
  //     q - (ky-1, kx-1), i.e. a 3x3 convolution of the bordered dY with the kernel flipped
  //     and its channel axes swapped: Wf[(8 - t)*Cout + o, c] = W[o, t*Cin + c].
  const Eigen::Index batch = x.rows();
  const Eigen::Index hw = Eigen::Index{h_} * w_;
  COSEARCH_ASSERT(dy.outerStride() == hw * cout_, "Conv2d: dy must be contiguous");
  bias.grad.setZero(1, cout_);
  dwt_.setZero(9 * cin_, cout_);
  if (dx != nullptr) {
    dx->resize(batch, hw * cin_);
    if (relu_out != nullptr) {
      COSEARCH_ASSERT(relu_out->rows() == batch && relu_out->cols() == hw * cin_,
                      "Conv2d::backward: relu_out shape");
    }
    wf_.resize(9 * cout_, cin_);
    for (int t = 0; t < 9; ++t) {
      for (int o = 0; o < cout_; ++o) {
        for (int c = 0; c < cin_; ++c) wf_((8 - t) * cout_ + o, c) = weight.value(o, t * cin_ + c);
      }
    }
  }
  const Eigen::Index zero = 0;
  // A^T for one input channel: the nine taps of each cell in a row of 9 (a 9-row tile
  // rather than nine single rows of the gathered form).
  const gemm::Gather gw1{
      .rows = 9, .row_off = &zero, .len = hw, .k_off = &zero, .ras = 1, .cas = 9};
  const gemm::Gather gw{.rows = cin_,
                        .row_off = tap_in_.data(),
                        .len = w_,
                        .k_off = row_in_.data(),
                        .ras = 1,
                        .cas = cin_};
  const gemm::Gather gx{.rows = w_,
                        .row_off = row_out_.data(),
                        .len = cout_,
                        .k_off = tap_out_.data(),
                        .ras = cout_,
                        .cas = 1};
  if (cin_ == 1) taps_.resize(hw, 9);
  for (Eigen::Index b = 0; b < batch; ++b) {
    const T* g = dy.data() + b * hw * cout_;
    add_column_sums<T>(Eigen::Map<const Matrix<T>>(g, hw, cout_), bias.grad, true);
    pad(x.row(b).data(), cin_, xpad_);
    if (cin_ == 1) {
      const T* src = xpad_.data();
      for (int yy = 0; yy < h_; ++yy) {
        for (int xx = 0; xx < w_; ++xx) {
          T* d = taps_.row(Eigen::Index{yy} * w_ + xx).data();
          const T* s = src + row_in_[static_cast<std::size_t>(yy)] + xx;
          for (int t = 0; t < 9; ++t) d[t] = s[tap_in_[static_cast<std::size_t>(t)]];
        }
      }
      gathered_product<T>(9, cout_, hw, taps_.data(), gw1, g, cout_, dwt_.data(), cout_,
                          {.accumulate = true});
    } else {
      gathered_product<T>(9 * cin_, cout_, hw, xpad_.data(), gw, g, cout_, dwt_.data(), cout_,
                          {.accumulate = true});
    }
    if (dx == nullptr) continue;
    pad(g, cout_, gpad_);
    gathered_product<T>(
        hw, cin_, 9 * cout_, gpad_.data(), gx, wf_.data(), cin_, dx->row(b).data(), cin_,
        {.gate = relu_out != nullptr ? relu_out->row(b).data() : nullptr, .ldg = cin_});
  }
  weight.grad.noalias() = dwt_.transpose();
}

// ---- activations -------------------------------------------------------------------------

template <class T>
void relu_forward(Matrix<T>& y) {
  y = y.cwiseMax(T{0});
}

template <class T>
void relu_backward(CRef<T> y, Matrix<T>& d) {
  d = (y.array() > T{0}).select(d, T{0});
}

template <class T>
void tanh_forward(Matrix<T>& y) {
  y = y.array().tanh();
}

template <class T>
void tanh_backward(CRef<T> y, Matrix<T>& d) {
  d.array() *= (T{1} - y.array().square());
}

// ---- LayerNorm ---------------------------------------------------------------------------

template <class T>
LayerNorm<T>::LayerNorm(int features, double eps) : n_{features}, eps_{eps} {
  gamma.resize(1, n_);
  gamma.value.setOnes();
  beta.resize(1, n_);
}

template <class T>
void LayerNorm<T>::forward(CRef<T> x, Matrix<T>& y, State& st) const {
  const Eigen::Index batch = x.rows();
  auto& xhat_ = st.xhat;
  auto& rstd_ = st.rstd;
  xhat_.resize(batch, n_);
  rstd_.resize(batch);
  y.resize(batch, n_);
  for (Eigen::Index b = 0; b < batch; ++b) {
    const T mean = x.row(b).mean();
    const T var = (x.row(b).array() - mean).square().mean();
    const T r = T{1} / std::sqrt(var + static_cast<T>(eps_));
    rstd_(b) = r;
    xhat_.row(b) = (x.row(b).array() - mean) * r;
    y.row(b) = xhat_.row(b).cwiseProduct(gamma.value.row(0)) + beta.value.row(0);
  }
}

template <class T>
void LayerNorm<T>::backward(CRef<T> dy, const State& st, Matrix<T>& dx) {
  const auto& xhat_ = st.xhat;
  const auto& rstd_ = st.rstd;
  // xhat = (x - mu) r; with g = dy * gamma:
  // dx = r (g - mean(g) - xhat mean(g xhat))   (the standard LayerNorm adjoint).
  gamma.grad = dy.cwiseProduct(xhat_).colwise().sum();
  beta.grad = dy.colwise().sum();
  const Eigen::Index batch = dy.rows();
  dx.resize(batch, n_);
  for (Eigen::Index b = 0; b < batch; ++b) {
    const auto g = (dy.row(b).array() * gamma.value.row(0).array()).eval();
    const T mg = g.mean();
    const T mgx = (g * xhat_.row(b).array()).mean();
    dx.row(b) = rstd_(b) * (g - mg - xhat_.row(b).array() * mgx);
  }
}

namespace {

// out[0, W) += the column sums of g's columns [j0, j0 + W), with the W sums kept in a local
// array (registers) over all rows, four rows per step.
template <int W, class T>
void add_column_block(CRef<T> g, Eigen::Index j0, T* out) {
  T acc[W];
  for (int j = 0; j < W; ++j) acc[j] = out[j];
  const Eigen::Index rows = g.rows();
  const Eigen::Index ld = g.outerStride();
  const T* p = g.data() + j0;
  Eigen::Index r = 0;
  for (; r + 4 <= rows; r += 4, p += 4 * ld) {
    for (int j = 0; j < W; ++j) acc[j] += (p[j] + p[ld + j]) + (p[2 * ld + j] + p[3 * ld + j]);
  }
  for (; r < rows; ++r, p += ld) {
    for (int j = 0; j < W; ++j) acc[j] += p[j];
  }
  for (int j = 0; j < W; ++j) out[j] = acc[j];
}

}  // namespace

template <class T>
void add_column_sums(CRef<T> g, Matrix<T>& out, bool accumulate) {
  if (!accumulate) out.setZero(1, g.cols());
  COSEARCH_ASSERT(out.rows() == 1 && out.cols() == g.cols(), "add_column_sums: shape");
  // Blocks of 32, 16, 8, then single columns: no dependent read-modify-write of out per
  // row, the chain that bounded this loop for a conv layer's hundreds of thousands of rows.
  Eigen::Index j = 0;
  for (; j + 32 <= g.cols(); j += 32) add_column_block<32, T>(g, j, out.data() + j);
  if (j + 16 <= g.cols()) {
    add_column_block<16, T>(g, j, out.data() + j);
    j += 16;
  }
  if (j + 8 <= g.cols()) {
    add_column_block<8, T>(g, j, out.data() + j);
    j += 8;
  }
  for (; j < g.cols(); ++j) add_column_block<1, T>(g, j, out.data() + j);
}

template <class T>
void concat_columns(CRef<T> a, CRef<T> b, Matrix<T>& out) {
  COSEARCH_ASSERT(a.rows() == b.rows(), "concat_columns: row counts differ");
  out.resize(a.rows(), a.cols() + b.cols());
  out.leftCols(a.cols()) = a;
  out.rightCols(b.cols()) = b;
}

#define COSEARCH_INSTANTIATE(T)                          \
  template class Linear<T>;                              \
  template class Conv2d<T>;                              \
  template class LayerNorm<T>;                           \
  template void relu_forward<T>(Matrix<T>&);             \
  template void relu_backward<T>(CRef<T>, Matrix<T>&);   \
  template void tanh_forward<T>(Matrix<T>&);             \
  template void tanh_backward<T>(CRef<T>, Matrix<T>&);   \
  template void concat_columns<T>(CRef<T>, CRef<T>, Matrix<T>&);   \
  template void add_column_sums<T>(CRef<T>, Matrix<T>&, bool);
COSEARCH_INSTANTIATE(float)
COSEARCH_INSTANTIATE(double)
#undef COSEARCH_INSTANTIATE

}  // namespace cosearch::learning
