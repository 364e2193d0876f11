#include "learning/nn/categorical.h"

#include <cmath>
#include <limits>

#include "core/assert.h"

namespace cosearch::learning {

template <class T>
void masked_log_softmax(CRef<T> logits, const MaskMatrix& mask, Matrix<T>& logp) {
  COSEARCH_ASSERT(logits.rows() == mask.rows() && logits.cols() == mask.cols(),
                  "masked_log_softmax: mask shape");
  COSEARCH_ASSERT((mask.array() != 0).rowwise().any().all(),
                  "masked_log_softmax: row without allowed action");
  // Branch-free, so that Eigen vectorises it: z = logits + (mask - 1) * 1e30 is the logit
  // where allowed and about -1e30 where masked; logp = z - max - log sum exp(z - max). A
  // masked exp is 0, or with Eigen's SSE exp (which clamps its argument at about -708) at
  // most 1e-307 next to the allowed terms' sum of at least 1: it never reaches the sum.
  logp = logits.array() + (mask.template cast<T>().array() - T{1}) * -kMaskedLogit<T>;
  const Eigen::Matrix<T, Eigen::Dynamic, 1> mx = logp.rowwise().maxCoeff();
  logp.colwise() -= mx;
  const Eigen::Matrix<T, Eigen::Dynamic, 1> lse = logp.array().exp().rowwise().sum().log();
  logp.colwise() -= lse;
}

template <class T>
void masked_entropy(CRef<T> logp, const MaskMatrix& mask,
                    Eigen::Matrix<T, Eigen::Dynamic, 1>& h) {
  // Masked entries have p = 0 natively, so they add 0 * (-1e30) = 0. With Eigen's SSE exp
  // p may be 1e-308 (see above), which adds about 1e-278 to H: below any rounding of H.
  (void)mask;
  h = -(logp.array().exp() * logp.array()).rowwise().sum();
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
  COSEARCH_ASSERT(last >= 0, "sample_masked: row without allowed action");
  return last;  // u beyond the rounded total: the last allowed action
}

template <class T>
int argmax_masked(CRef<T> logits, const MaskMatrix& mask, Eigen::Index row) {
  int best = -1;
  for (Eigen::Index a = 0; a < logits.cols(); ++a) {
    if (mask(row, a) == 0) continue;
    if (best < 0 || logits(row, a) > logits(row, best)) best = static_cast<int>(a);
  }
  COSEARCH_ASSERT(best >= 0, "argmax_masked: row without allowed action");
  return best;
}

template <class T>
void masked_categorical_backward(CRef<T> logp, const MaskMatrix& mask,
                                 const Eigen::Ref<const Eigen::VectorXi>& actions,
                                 const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& c_logp,
                                 const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& c_ent,
                                 Matrix<T>& dlogits) {
  // log p_j = z_j - lse(z): d log p_a / dz_j = 1[j=a] - p_j.
  // H = -sum p log p: dH/dz_j = -p_j (log p_j + H). Masked entries have p = 0: gradient 0,
  // set explicitly at the end because Eigen's SSE exp gives 1e-308 there (see above), and
  // 1e-308 times the -1e30 offset is not 0.
  dlogits = logp.array().exp();  // p
  const Eigen::Matrix<T, Eigen::Dynamic, 1> h =
      -(dlogits.array() * logp.array()).rowwise().sum();
  // dlogits = -p (c_logp + c_ent (log p + H)), then + c_logp at the taken action.
  Matrix<T> g = logp.array().colwise() + h.array();
  g.array().colwise() *= c_ent.array();
  g.array().colwise() += c_logp.array();
  dlogits.array() *= -g.array();
  for (Eigen::Index b = 0; b < logp.rows(); ++b) {
    dlogits(b, actions(b)) += c_logp(b);
    for (Eigen::Index a = 0; a < logp.cols(); ++a) {
      if (mask(b, a) == 0) dlogits(b, a) = T{0};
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
