#include "learning/nn/net.h"

#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/QR>

#include "core/assert.h"
#include "learning/nn/gemm.h"

namespace cosearch::learning {

template <class T>
void orthogonal_init(Matrix<T>& w, double gain, Rng& rng) {
  const Eigen::Index rows = w.rows();
  const Eigen::Index cols = w.cols();
  const bool transposed = rows < cols;
  Eigen::MatrixXd a(transposed ? cols : rows, transposed ? rows : cols);
  // Draw in the weight's row-major order, then lay the tall matrix out for the QR.
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      (transposed ? a(c, r) : a(r, c)) = rng.normal();
    }
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(a.rows(), a.cols());
  for (Eigen::Index k = 0; k < a.cols(); ++k) {
    if (qr.matrixQR()(k, k) < 0) q.col(k) *= -1.0;
  }
  q *= gain;
  if (transposed) {
    w = q.transpose().cast<T>();
  } else {
    w = q.cast<T>();
  }
}

template <class T>
Net<T>::Net(const NetSpec& spec) : spec_{spec} {
  COSEARCH_ASSERT(spec.input_dim > 0 && spec.output_dim > 0, "Net: empty spec");
  int in = spec.input_dim;
  if (!spec.conv_channels.empty()) {
    COSEARCH_ASSERT(!spec.map.empty(), "Net: conv layers need a map");
    COSEARCH_ASSERT(spec.map.size() <= spec.input_dim, "Net: map larger than input");
    int c = spec.map.channels;
    for (int co : spec.conv_channels) {
      convs_.emplace_back(c, co, spec.map.height, spec.map.width);
      c = co;
    }
    flat_dim_ = spec.input_dim - spec.map.size();
    conv_out_dim_ = spec.map.height * spec.map.width * c;
    in = conv_out_dim_ + flat_dim_;
  }
  for (int h : spec.hidden) {
    fcs_.emplace_back(in, h);
    if (spec.layer_norm) norms_.emplace_back(h);
    in = h;
  }
  fcs_.emplace_back(in, spec.output_dim);
}

template <class T>
void Net<T>::init(Rng& rng) {
  const double hidden_gain = spec_.activation == Activation::kReLU ? std::sqrt(2.0) : 5.0 / 3.0;
  for (auto& c : convs_) {
    orthogonal_init(c.weight.value, hidden_gain, rng);
    c.bias.value.setZero();
  }
  for (std::size_t l = 0; l < fcs_.size(); ++l) {
    const bool output = l + 1 == fcs_.size();
    orthogonal_init(fcs_[l].weight.value, output ? spec_.output_gain : hidden_gain, rng);
    fcs_[l].bias.value.setZero();
  }
}

namespace {

template <class T>
void activate(Activation a, Matrix<T>& y) {
  if (a == Activation::kReLU) {
    relu_forward(y);
  } else {
    tanh_forward(y);
  }
}

template <class T>
void activate_backward(Activation a, const Matrix<T>& y, Matrix<T>& d) {
  if (a == Activation::kReLU) {
    relu_backward<T>(y, d);
  } else {
    tanh_backward<T>(y, d);
  }
}

}  // namespace

template <class T>
void Net<T>::forward(CRef<T> x, Cache& c) const {
  COSEARCH_ASSERT(x.cols() == spec_.input_dim, "Net::forward: input width");
  const std::size_t nh = spec_.hidden.size();
  c.conv.resize(convs_.size());
  c.act.resize(nh);
  c.norm.resize(norms_.size());
  c.norm_state.resize(norms_.size());
  auto layer_out = [&](std::size_t l) -> Matrix<T>& {
    return spec_.layer_norm ? c.norm[l] : c.act[l];
  };
  // A ReLU right after a layer is fused into its product's store.
  const bool relu = spec_.activation == Activation::kReLU;
  for (std::size_t l = 0; l < fcs_.size(); ++l) {
    Matrix<T>& y = l < nh ? c.act[l] : c.out;
    const bool fuse = l < nh && relu;
    if (l == 0 && !convs_.empty()) {
      for (std::size_t k = 0; k < convs_.size(); ++k) {
        if (k == 0) {
          convs_[k].forward(x.leftCols(spec_.map.size()), c.conv[k], /*relu=*/true);
        } else {
          convs_[k].forward(c.conv[k - 1], c.conv[k], /*relu=*/true);
        }
      }
      // Flatten is free (HWC rows); the join [conv | flat] is two products into one output.
      const auto& fc = fcs_[0];
      const auto& w = fc.weight.value;
      const Matrix<T>& conv = c.conv.back();
      if constexpr (std::is_same_v<T, float>) {
        const Eigen::Index rows = x.rows();
        const Eigen::Index width = w.cols();
        y.resize(rows, w.rows());
        const gemm::Epilogue last{.accumulate = flat_dim_ > 0, .bias = fc.bias.value.data(),
                                  .relu = fuse};
        gemm::nt(rows, w.rows(), conv_out_dim_, conv.data(), conv_out_dim_, w.data(), width,
                 y.data(), y.cols(), flat_dim_ > 0 ? gemm::Epilogue{} : last);
        if (flat_dim_ > 0) {
          gemm::nt(rows, w.rows(), flat_dim_, x.data() + spec_.map.size(), x.outerStride(),
                   w.data() + conv_out_dim_, width, y.data(), y.cols(), last);
        }
      } else {
        broadcast_rows(fc.bias.value, x.rows(), y);
        y.noalias() += conv * w.leftCols(conv_out_dim_).transpose();
        if (flat_dim_ > 0) y.noalias() += x.rightCols(flat_dim_) * w.rightCols(flat_dim_).transpose();
        if (fuse) relu_forward(y);
      }
    } else if (l == 0) {
      fcs_[0].forward(x, y, fuse);
    } else {
      fcs_[l].forward(layer_out(l - 1), y, fuse);
    }
    if (l < nh) {
      if (!relu) activate(spec_.activation, y);
      if (spec_.layer_norm) norms_[l].forward(y, c.norm[l], c.norm_state[l]);
    }
  }
}

template <class T>
void Net<T>::backward(CRef<T> x, Cache& c, CRef<T> dout, Matrix<T>* dx) {
  const std::size_t nh = fcs_.size() - 1;
  c.grad.resize(nh);
  if (spec_.layer_norm) c.norm_grad.resize(nh);
  // Without LayerNorm, a ReLU's backward (zero where its output is 0) is fused into the
  // product that computes the gradient w.r.t. its output.
  const bool fuse = spec_.activation == Activation::kReLU && !spec_.layer_norm;
  for (std::size_t l = fcs_.size(); l-- > 0;) {
    // The gradient w.r.t. layer l's product (before its activation).
    const CRef<T> g = l == nh ? dout : CRef<T>(c.grad[l]);
    if (l > 0) {
      const Matrix<T>& in = spec_.layer_norm ? c.norm[l - 1] : c.act[l - 1];
      Matrix<T>& d = c.grad[l - 1];
      // Back through LayerNorm (if any) and the activation of hidden layer l-1.
      if (spec_.layer_norm) {
        fcs_[l].backward(in, g, &c.norm_grad[l - 1]);
        norms_[l - 1].backward(c.norm_grad[l - 1], c.norm_state[l - 1], d);
      } else {
        fcs_[l].backward(in, g, &d, fuse ? &c.act[l - 1] : nullptr);
      }
      if (!fuse) activate_backward(spec_.activation, c.act[l - 1], d);
    } else if (convs_.empty()) {
      fcs_[0].backward(x, g, dx);
    } else {
      auto& fc = fcs_[0];
      const Eigen::Index rows = x.rows();
      const Eigen::Index width = fc.weight.value.cols();
      const Eigen::Index outs = fc.weight.value.rows();
      const Matrix<T>& conv = c.conv.back();
      c.conv_grad.resize(convs_.size());
      Matrix<T>& d = c.conv_grad.back();
      d.resize(rows, conv_out_dim_);
      add_column_sums<T>(g, fc.bias.grad, false);
      if constexpr (std::is_same_v<T, float>) {
        // dW = g^T [conv | flat], written in place into the two column blocks of the
        // gradient; d conv = g W_conv, zeroed where the last conv's ReLU output was 0.
        const Eigen::Index ldg = g.outerStride();
        gemm::nn(outs, conv_out_dim_, rows, g.data(), 1, ldg, conv.data(), conv_out_dim_,
                 fc.weight.grad.data(), width);
        if (flat_dim_ > 0) {
          gemm::nn(outs, flat_dim_, rows, g.data(), 1, ldg, x.data() + spec_.map.size(),
                   x.outerStride(), fc.weight.grad.data() + conv_out_dim_, width);
        }
        gemm::nn(rows, conv_out_dim_, outs, g.data(), ldg, 1, fc.weight.value.data(), width,
                 d.data(), conv_out_dim_, {.gate = conv.data(), .ldg = conv_out_dim_});
      } else {
        const auto w = fc.weight.value.leftCols(conv_out_dim_);
        fc.weight.grad.leftCols(conv_out_dim_).noalias() = g.transpose() * conv;
        if (flat_dim_ > 0) {
          fc.weight.grad.rightCols(flat_dim_).noalias() = g.transpose() * x.rightCols(flat_dim_);
        }
        d.noalias() = g * w;
        relu_backward<T>(conv, d);
      }
      if (dx != nullptr) {
        dx->resize(rows, spec_.input_dim);
        if (flat_dim_ > 0) {
          dx->rightCols(flat_dim_).noalias() = g * fc.weight.value.rightCols(flat_dim_);
        }
      }
      for (std::size_t k = convs_.size(); k-- > 0;) {
        // The last conv's ReLU was applied above; each earlier one's in the input gradient
        // of the layer after it.
        if (k > 0) {
          convs_[k].backward(c.conv[k - 1], c.conv_grad[k], &c.conv_grad[k - 1], &c.conv[k - 1]);
        } else if (dx != nullptr) {
          convs_[0].backward(x.leftCols(spec_.map.size()), c.conv_grad[0], &c.map_grad);
          dx->leftCols(spec_.map.size()) = c.map_grad;
        } else {
          convs_[0].backward(x.leftCols(spec_.map.size()), c.conv_grad[0], nullptr);
        }
      }
    }
  }
}

template <class T>
ParamList<T> Net<T>::params() {
  ParamList<T> out;
  for (auto& c : convs_) c.append_params(out);
  for (auto& f : fcs_) f.append_params(out);
  for (auto& n : norms_) n.append_params(out);
  return out;
}

template <class T>
std::vector<const Param<T>*> Net<T>::params() const {
  auto list = const_cast<Net*>(this)->params();
  return {list.begin(), list.end()};
}

template <class T>
std::int64_t Net<T>::num_parameters() const {
  std::int64_t n = 0;
  for (const Param<T>* p : params()) n += p->value.size();
  return n;
}

template <class T>
std::int64_t Net<T>::forward_macs() const {
  std::int64_t n = 0;
  for (const auto& c : convs_) {
    n += std::int64_t{c.height()} * c.width() * c.out_channels() * 9 * c.in_channels();
  }
  for (const auto& f : fcs_) n += std::int64_t{f.in_features()} * f.out_features();
  return n;
}

template <class T>
std::int64_t Net<T>::backward_macs() const {
  std::int64_t n = forward_macs();  // the weight gradients
  for (std::size_t k = 1; k < convs_.size(); ++k) {
    const auto& c = convs_[k];
    n += std::int64_t{c.height()} * c.width() * c.out_channels() * 9 * c.in_channels();
  }
  for (std::size_t l = 1; l < fcs_.size(); ++l) {
    n += std::int64_t{fcs_[l].in_features()} * fcs_[l].out_features();
  }
  if (!convs_.empty()) n += std::int64_t{conv_out_dim_} * fcs_[0].out_features();
  return n;
}

template <class T>
void Net<T>::copy_weights_from(const Net& other) {
  COSEARCH_ASSERT(other.spec_ == spec_, "copy_weights_from: other spec");
  auto dst = params();
  auto src = other.params();
  for (std::size_t i = 0; i < dst.size(); ++i) dst[i]->value = src[i]->value;
}

template void orthogonal_init<float>(Matrix<float>&, double, Rng&);
template void orthogonal_init<double>(Matrix<double>&, double, Rng&);
template class Net<float>;
template class Net<double>;

}  // namespace cosearch::learning
