#pragma once

#include <cstdint>

#include "learning/nn/tensor.h"
#include "learning/rng.h"

namespace cosearch::learning {

/// Masked categorical distribution over the logits of each row (the masked softmax of
/// MAPPO's action head). Forbidden actions get probability exactly 0 and log-probability
/// about kMaskedLogit (finite, so that 0 * log p stays 0); a row needs at least one allowed
/// action.

/// The logit offset of a forbidden action (official MAPPO uses -1e10).
template <class T>
inline constexpr T kMaskedLogit = T(-1e30);

/// logp (B, A) = log softmax of the allowed logits; about -1e30 where mask is 0.
template <class T>
void masked_log_softmax(CRef<T> logits, const MaskMatrix& mask, Matrix<T>& logp);

/// Entropy of each row, -sum_{allowed} p log p, from masked_log_softmax's output.
template <class T>
void masked_entropy(CRef<T> logp, const MaskMatrix& mask, Eigen::Matrix<T, Eigen::Dynamic, 1>& h);

/// Draws one action of row `row` by inversion over the allowed actions only (a masked
/// action is never returned, also under rounding).
template <class T>
int sample_masked(CRef<T> logp, const MaskMatrix& mask, Eigen::Index row, Rng& rng);

/// The allowed action of highest logit of row `row` (the lowest index on ties).
template <class T>
int argmax_masked(CRef<T> logits, const MaskMatrix& mask, Eigen::Index row);

/// Gradient w.r.t. the logits of L = sum_b [ c_logp(b) log p(a_b) + c_ent(b) H_b ]:
/// dL/dz_j = c_logp (1[j = a] - p_j) - c_ent p_j (log p_j + H) for allowed j, 0 for masked.
template <class T>
void masked_categorical_backward(CRef<T> logp, const MaskMatrix& mask,
                                 const Eigen::Ref<const Eigen::VectorXi>& actions,
                                 const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& c_logp,
                                 const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& c_ent,
                                 Matrix<T>& dlogits);

}  // namespace cosearch::learning
