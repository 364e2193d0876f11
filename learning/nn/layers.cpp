#include "learning/nn/layers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "learning/assert.h"
#include "learning/nn/gemm.h"

namespace cosearch::learning {

// ---- Linear ------------------------------------------------------------------------------

template <class T>
Linear<T>::Linear(int in_features, int out_features) : in_{in_features}, out_{out_features} {
  COSEARCH_LEARNING_ASSERT(in_features > 0 && out_features > 0, "Linear: sizes must be > 0");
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
  COSEARCH_LEARNING_ASSERT(x.cols() == in_, "Linear::forward: input width");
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
        COSEARCH_LEARNING_ASSERT(relu_out->rows() == rows && relu_out->cols() == in_,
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

#ifndef COSEARCH_CONV_CHUNK_BYTES
#define COSEARCH_CONV_CHUNK_BYTES (1 << 20)
#endif
constexpr Eigen::Index kConvChunkBytes = COSEARCH_CONV_CHUNK_BYTES;

template <class T>
Conv2d<T>::Conv2d(int in_channels, int out_channels, int height, int width)
    : cin_{in_channels}, cout_{out_channels}, h_{height}, w_{width} {
  COSEARCH_LEARNING_ASSERT(cin_ > 0 && cout_ > 0 && h_ > 0 && w_ > 0, "Conv2d: sizes > 0");
  weight.resize(cout_, 9 * cin_);
  bias.resize(1, cout_);
}

template <class T>
Eigen::Index Conv2d<T>::chunk_samples() const {
  // im2col blocks of about kConvChunkBytes: large enough for efficient GEMMs, small enough
  // to stay in the last-level cache.
  const Eigen::Index per_sample = Eigen::Index{h_} * w_ * 9 * cin_ * Eigen::Index{sizeof(T)};
  return std::max<Eigen::Index>(1, kConvChunkBytes / per_sample);
}

template <class T>
void Conv2d<T>::im2col(CRef<T> x, Eigen::Index b0, Eigen::Index n, Matrix<T>& cols) const {
  const Eigen::Index hw = Eigen::Index{h_} * w_;
  cols.resize(n * hw, 9 * cin_);
  const std::size_t cbytes = sizeof(T) * static_cast<std::size_t>(cin_);
  for (Eigen::Index b = 0; b < n; ++b) {
    const T* src = x.row(b0 + b).data();
    for (int yy = 0; yy < h_; ++yy) {
      for (int xx = 0; xx < w_; ++xx) {
        T* dst = cols.row(b * hw + yy * w_ + xx).data();
        for (int ky = 0; ky < 3; ++ky) {
          const int sy = yy + ky - 1;
          for (int kx = 0; kx < 3; ++kx) {
            const int sx = xx + kx - 1;
            T* d = dst + (ky * 3 + kx) * cin_;
            if (sy < 0 || sy >= h_ || sx < 0 || sx >= w_) {
              std::memset(d, 0, cbytes);
            } else {
              std::memcpy(d, src + (Eigen::Index{sy} * w_ + sx) * cin_, cbytes);
            }
          }
        }
      }
    }
  }
}

template <class T>
void Conv2d<T>::forward_direct(CRef<T> x, Matrix<T>& y) const {
  // y[p, :] = b + sum over in-map taps k of x[p + off_k] * W[:, k]; the inner loops run over
  // Cout contiguous outputs (vectorised by the compiler).
  const Eigen::Index hw = Eigen::Index{h_} * w_;
  const int co = cout_;
  y.resize(x.rows(), hw * co);
  wt_ = weight.value.transpose();  // (9, Cout): one row per tap
  const T* wt = wt_.data();
  const T* bias_p = bias.value.data();
  for (Eigen::Index b = 0; b < x.rows(); ++b) {
    const T* src = x.row(b).data();
    T* dst = y.row(b).data();
    for (int yy = 0; yy < h_; ++yy) {
      for (int xx = 0; xx < w_; ++xx) {
        T* out = dst + (Eigen::Index{yy} * w_ + xx) * co;
        for (int c = 0; c < co; ++c) out[c] = bias_p[c];
        for (int ky = 0; ky < 3; ++ky) {
          const int sy = yy + ky - 1;
          if (sy < 0 || sy >= h_) continue;
          for (int kx = 0; kx < 3; ++kx) {
            const int sx = xx + kx - 1;
            if (sx < 0 || sx >= w_) continue;
            const T v = src[Eigen::Index{sy} * w_ + sx];
            const T* wk = wt + (ky * 3 + kx) * co;
            for (int c = 0; c < co; ++c) out[c] += v * wk[c];
          }
        }
      }
    }
  }
}

template <class T>
void Conv2d<T>::weight_grad_direct(CRef<T> x, CRef<T> dy) {
  // dW[:, k] = sum_p dy[p, :] x[p + off_k]; db = sum_p dy[p, :].
  const int co = cout_;
  Matrix<T> gt = Matrix<T>::Zero(9, co);  // (9, Cout)
  Matrix<T> db = Matrix<T>::Zero(1, co);
  T* gtp = gt.data();
  T* dbp = db.data();
  for (Eigen::Index b = 0; b < x.rows(); ++b) {
    const T* src = x.row(b).data();
    const T* g = dy.row(b).data();
    for (int yy = 0; yy < h_; ++yy) {
      for (int xx = 0; xx < w_; ++xx) {
        const T* gp = g + (Eigen::Index{yy} * w_ + xx) * co;
        for (int c = 0; c < co; ++c) dbp[c] += gp[c];
        for (int ky = 0; ky < 3; ++ky) {
          const int sy = yy + ky - 1;
          if (sy < 0 || sy >= h_) continue;
          for (int kx = 0; kx < 3; ++kx) {
            const int sx = xx + kx - 1;
            if (sx < 0 || sx >= w_) continue;
            const T v = src[Eigen::Index{sy} * w_ + sx];
            T* gk = gtp + (ky * 3 + kx) * co;
            for (int c = 0; c < co; ++c) gk[c] += v * gp[c];
          }
        }
      }
    }
  }
  weight.grad = gt.transpose();
  bias.grad = db;
}

template <class T>
void Conv2d<T>::forward(CRef<T> x, Matrix<T>& y, bool relu) const {
  COSEARCH_LEARNING_ASSERT(x.cols() == Eigen::Index{h_} * w_ * cin_, "Conv2d: input width");
  if (cin_ == 1) {
    forward_direct(x, y);
    if (relu) relu_forward(y);
    return;
  }
  const Eigen::Index batch = x.rows();
  const Eigen::Index hw = Eigen::Index{h_} * w_;
  y.resize(batch, hw * cout_);
  const Eigen::Index chunk = chunk_samples();
  if constexpr (fast<T>) {
    wt_.resize(9 * cin_, cout_);
    wt_.noalias() = weight.value.transpose();
  }
  for (Eigen::Index b0 = 0; b0 < batch; b0 += chunk) {
    const Eigen::Index n = std::min(chunk, batch - b0);
    im2col(x, b0, n, cols_);
    // The rows b0..b0+n of y, seen as (n*H*W, Cout): the same memory, since y is row-major.
    if constexpr (fast<T>) {
      gemm::nn(n * hw, cout_, 9 * cin_, cols_.data(), 9 * cin_, 1, wt_.data(), cout_,
               y.row(b0).data(), cout_, {.bias = bias.value.data(), .relu = relu});
    } else {
      Eigen::Map<Matrix<T>> out(y.row(b0).data(), n * hw, cout_);
      for (Eigen::Index r = 0; r < n * hw; ++r) out.row(r) = bias.value.row(0);
      out.noalias() += cols_ * weight.value.transpose();
      if (relu) out = out.cwiseMax(T{0});
    }
  }
}

template <class T>
void Conv2d<T>::backward(CRef<T> x, CRef<T> dy, Matrix<T>* dx) {
  // Per chunk, with Y = cols W^T + b: dW += dY^T cols, db += 1^T dY, dcols = dY W, and
  // col2im scatters dcols back onto the input cells (the adjoint of im2col).
  const Eigen::Index batch = x.rows();
  const Eigen::Index hw = Eigen::Index{h_} * w_;
  COSEARCH_LEARNING_ASSERT(dy.outerStride() == hw * cout_, "Conv2d: dy must be contiguous");
  if (cin_ == 1 && dx == nullptr) {
    weight_grad_direct(x, dy);
    return;
  }
  weight.grad.setZero();
  bias.grad.setZero();
  // The float kernels accumulate dW^T = cols^T dY (9*Cin x Cout): whole tiles of 12 rows x
  // 32 columns, where dW itself (Cout rows) leaves partial tiles.
  if constexpr (fast<T>) dwt_.setZero(9 * cin_, cout_);
  if (dx != nullptr) dx->resize(batch, hw * cin_);
  const Eigen::Index chunk = chunk_samples();
  for (Eigen::Index b0 = 0; b0 < batch; b0 += chunk) {
    const Eigen::Index n = std::min(chunk, batch - b0);
    im2col(x, b0, n, cols_);
    Eigen::Map<const Matrix<T>> g(dy.row(b0).data(), n * hw, cout_);
    add_column_sums<T>(g, bias.grad, true);
    if constexpr (fast<T>) {
      gemm::nn(9 * cin_, cout_, n * hw, cols_.data(), 1, 9 * cin_, g.data(), cout_,
               dwt_.data(), cout_, {.accumulate = true});
    } else {
      weight.grad.noalias() += g.transpose() * cols_;
    }
    if (dx == nullptr) continue;
    dcols_.resize(n * hw, 9 * cin_);
    if constexpr (fast<T>) {
      gemm::nn(n * hw, 9 * cin_, cout_, g.data(), cout_, 1, weight.value.data(), 9 * cin_,
               dcols_.data(), 9 * cin_);
    } else {
      dcols_.noalias() = g * weight.value;
    }
    // col2im as a gather: input cell q takes tap (ky, kx) of output cell q - (ky-1, kx-1),
    // so each input cell is written once (no zero fill, no read-modify-write).
    const int ci = cin_;
    for (Eigen::Index b = 0; b < n; ++b) {
      T* dst = dx->row(b0 + b).data();
      const T* src = dcols_.row(b * hw).data();
      const Eigen::Index row = 9 * Eigen::Index{ci};
      for (int yy = 0; yy < h_; ++yy) {
        for (int xx = 0; xx < w_; ++xx) {
          T* d = dst + (Eigen::Index{yy} * w_ + xx) * ci;
          for (int c = 0; c < ci; ++c) d[c] = T{0};
          for (int ky = 0; ky < 3; ++ky) {
            const int py = yy - ky + 1;
            if (py < 0 || py >= h_) continue;
            for (int kx = 0; kx < 3; ++kx) {
              const int px = xx - kx + 1;
              if (px < 0 || px >= w_) continue;
              const T* s = src + (Eigen::Index{py} * w_ + px) * row + (ky * 3 + kx) * ci;
              for (int c = 0; c < ci; ++c) d[c] += s[c];
            }
          }
        }
      }
    }
  }
  if constexpr (fast<T>) weight.grad.noalias() = dwt_.transpose();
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

template <class T>
void add_column_sums(CRef<T> g, Matrix<T>& out, bool accumulate) {
  if (!accumulate) out.setZero(1, g.cols());
  COSEARCH_LEARNING_ASSERT(out.rows() == 1 && out.cols() == g.cols(), "add_column_sums: shape");
  for (Eigen::Index r = 0; r < g.rows(); ++r) out.row(0) += g.row(r);
}

template <class T>
void concat_columns(CRef<T> a, CRef<T> b, Matrix<T>& out) {
  COSEARCH_LEARNING_ASSERT(a.rows() == b.rows(), "concat_columns: row counts differ");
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
