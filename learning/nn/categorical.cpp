#include "learning/nn/categorical.h"

#include <cmath>
#include <limits>

#include "learning/assert.h"

namespace cosearch::learning {

template <class T>
void masked_log_softmax(CRef<T> logits, const MaskMatrix& mask, Matrix<T>& logp) {
  COSEARCH_LEARNING_ASSERT(logits.rows() == mask.rows() && logits.cols() == mask.cols(),
                           "masked_log_softmax: mask shape");
  const Eigen::Index rows = logits.rows();
  const Eigen::Index cols = logits.cols();
  logp.resize(rows, cols);
  const T neg_inf = -std::numeric_limits<T>::infinity();
  for (Eigen::Index b = 0; b < rows; ++b) {
    T mx = neg_inf;
    for (Eigen::Index a = 0; a < cols; ++a) {
      if (mask(b, a) != 0 && logits(b, a) > mx) mx = logits(b, a);
    }
    COSEARCH_LEARNING_ASSERT(mx != neg_inf, "masked_log_softmax: row without allowed action");
    T sum = 0;
    for (Eigen::Index a = 0; a < cols; ++a) {
      if (mask(b, a) != 0) sum += std::exp(logits(b, a) - mx);
    }
    const T lse = mx + std::log(sum);
    for (Eigen::Index a = 0; a < cols; ++a) {
      logp(b, a) = mask(b, a) != 0 ? logits(b, a) - lse : neg_inf;
    }
  }
}

template <class T>
void masked_entropy(CRef<T> logp, const MaskMatrix& mask,
                    Eigen::Matrix<T, Eigen::Dynamic, 1>& h) {
  h.resize(logp.rows());
  for (Eigen::Index b = 0; b < logp.rows(); ++b) {
    T s = 0;
    for (Eigen::Index a = 0; a < logp.cols(); ++a) {
      if (mask(b, a) != 0) s -= std::exp(logp(b, a)) * logp(b, a);
    }
    h(b) = s;
  }
}

template <class T>
int sample_masked(CRef<T> logp, const MaskMatrix& mask, Eigen::Index row, Rng& rng) {
  const double u = rng.uniform();
  double cdf = 0;
  int last = -1;
  for (Eigen::Index a = 0; a < logp.cols(); ++a) {
    if (mask(row, a) == 0) continue;
    last = static_cast<int>(a);
    cdf += std::exp(static_cast<double>(logp(row, a)));
    if (u < cdf) return last;
  }
  COSEARCH_LEARNING_ASSERT(last >= 0, "sample_masked: row without allowed action");
  return last;  // u beyond the rounded total: the last allowed action
}

template <class T>
int argmax_masked(CRef<T> logits, const MaskMatrix& mask, Eigen::Index row) {
  int best = -1;
  for (Eigen::Index a = 0; a < logits.cols(); ++a) {
    if (mask(row, a) == 0) continue;
    if (best < 0 || logits(row, a) > logits(row, best)) best = static_cast<int>(a);
  }
  COSEARCH_LEARNING_ASSERT(best >= 0, "argmax_masked: row without allowed action");
  return best;
}

template <class T>
void masked_categorical_backward(CRef<T> logp, const MaskMatrix& mask,
                                 const Eigen::Ref<const Eigen::VectorXi>& actions,
                                 const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& c_logp,
                                 const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& c_ent,
                                 Matrix<T>& dlogits) {
  // log p_j = z_j - lse(z): d log p_a / dz_j = 1[j=a] - p_j.
  // H = -sum p log p: dH/dz_j = -p_j (log p_j + H).
  dlogits.setZero(logp.rows(), logp.cols());
  for (Eigen::Index b = 0; b < logp.rows(); ++b) {
    T h = 0;
    for (Eigen::Index a = 0; a < logp.cols(); ++a) {
      if (mask(b, a) != 0) h -= std::exp(logp(b, a)) * logp(b, a);
    }
    for (Eigen::Index a = 0; a < logp.cols(); ++a) {
      if (mask(b, a) == 0) continue;
      const T p = std::exp(logp(b, a));
      dlogits(b, a) = c_logp(b) * ((a == actions(b) ? T{1} : T{0}) - p) -
                      c_ent(b) * p * (logp(b, a) + h);
    }
  }
}

#define COSEARCH_INSTANTIATE(T)                                                              \
  template void masked_log_softmax<T>(CRef<T>, const MaskMatrix&, Matrix<T>&);             \
  template void masked_entropy<T>(CRef<T>, const MaskMatrix&,                              \
                                  Eigen::Matrix<T, Eigen::Dynamic, 1>&);                   \
  template int sample_masked<T>(CRef<T>, const MaskMatrix&, Eigen::Index, Rng&);           \
  template int argmax_masked<T>(CRef<T>, const MaskMatrix&, Eigen::Index);                 \
  template void masked_categorical_backward<T>(                                            \
      CRef<T>, const MaskMatrix&, const Eigen::Ref<const Eigen::VectorXi>&,                \
      const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>&,                        \
      const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>&, Matrix<T>&);
COSEARCH_INSTANTIATE(float)
COSEARCH_INSTANTIATE(double)
#undef COSEARCH_INSTANTIATE

}  // namespace cosearch::learning
