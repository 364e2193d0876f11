#include "learning/nn/optim.h"

#include <algorithm>
#include <cmath>

#include "core/assert.h"

namespace cosearch::learning {

template <class T>
Adam<T>::Adam(const ParamList<T>& params, AdamConfig config) : config_{config} {
  for (const Param<T>* p : params) {
    m_.push_back(Matrix<T>::Zero(p->value.rows(), p->value.cols()));
    v_.push_back(Matrix<T>::Zero(p->value.rows(), p->value.cols()));
  }
}

template <class T>
void Adam<T>::step(const ParamList<T>& params, T grad_scale) {
  COSEARCH_ASSERT(params.size() == m_.size(), "Adam::step: parameter list changed");
  ++t_;
  const T b1 = static_cast<T>(config_.beta1);
  const T b2 = static_cast<T>(config_.beta2);
  const T c1 = static_cast<T>(1.0 - std::pow(config_.beta1, static_cast<double>(t_)));
  const T c2 = static_cast<T>(1.0 - std::pow(config_.beta2, static_cast<double>(t_)));
  const T step = static_cast<T>(config_.lr) / c1;
  const T sqrt_c2 = std::sqrt(c2);
  const T eps = static_cast<T>(config_.eps);
  // Chunk by chunk, so that the three element-wise passes (m, v, then the parameter) find
  // the chunk in L1: one trip through memory for a 20 MB layer instead of three, with the
  // same per-element arithmetic as whole-array passes.
  using Array = Eigen::Array<T, Eigen::Dynamic, 1>;
  constexpr Eigen::Index kChunk = 2048;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const Eigen::Index n = m_[i].size();
    COSEARCH_ASSERT(params[i]->grad.size() == n && params[i]->value.size() == n,
                    "Adam::step: parameter shape changed");
    for (Eigen::Index j0 = 0; j0 < n; j0 += kChunk) {
      const Eigen::Index len = std::min(kChunk, n - j0);
      Eigen::Map<Array> m(m_[i].data() + j0, len);
      Eigen::Map<Array> v(v_[i].data() + j0, len);
      Eigen::Map<Array> p(params[i]->value.data() + j0, len);
      const Eigen::Map<const Array> grad(params[i]->grad.data() + j0, len);
      // PyTorch: denom = sqrt(v) / sqrt(c2) + eps; p -= (lr / c1) * m / denom. The clipping
      // factor is applied as the gradient is read (the same product that scaling the
      // gradient in place would store), which saves a pass over the large layers' gradients.
      if (grad_scale != T{1}) {
        const auto g = grad * grad_scale;
        m = b1 * m + (T{1} - b1) * g;
        v = b2 * v + (T{1} - b2) * g.square();
      } else {
        m = b1 * m + (T{1} - b1) * grad;
        v = b2 * v + (T{1} - b2) * grad.square();
      }
      p -= step * m / (v.sqrt() / sqrt_c2 + eps);
    }
  }
}

template <class T>
double grad_norm(const ParamList<T>& params) {
  double s = 0;
  for (const Param<T>* p : params) s += static_cast<double>(p->grad.squaredNorm());
  return std::sqrt(s);
}

template <class T>
double clip_grad_norm(const ParamList<T>& params, double max_norm) {
  const double norm = grad_norm(params);
  if (norm > max_norm) {
    const T scale = static_cast<T>(max_norm / (norm + 1e-6));
    for (Param<T>* p : params) p->grad *= scale;
  }
  return norm;
}

template class Adam<float>;
template class Adam<double>;
template double grad_norm<float>(const ParamList<float>&);
template double grad_norm<double>(const ParamList<double>&);
template double clip_grad_norm<float>(const ParamList<float>&, double);
template double clip_grad_norm<double>(const ParamList<double>&, double);

}  // namespace cosearch::learning
