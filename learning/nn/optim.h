#pragma once

#include <cstdint>
#include <vector>

#include "learning/nn/tensor.h"

namespace cosearch::learning {

/// Adam (Kingma and Ba 2015) with PyTorch's update rule:
/// m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2;
/// p -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps).
struct AdamConfig {
  double lr = 5e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-5;  ///< official MAPPO's opti_eps
};

template <class T>
class Adam {
 public:
  Adam() = default;
  /// Moments sized after `params` (the optimiser keeps its own copy of the shapes).
  Adam(const ParamList<T>& params, AdamConfig config);

  /// One step on `params` (the same list, in the same order, as at construction), with every
  /// gradient taken times `grad_scale` (see clip_scale; the gradients are left as they are).
  void step(const ParamList<T>& params, T grad_scale = T{1});

  const AdamConfig& config() const { return config_; }
  void set_lr(double lr) { config_.lr = lr; }
  std::int64_t steps() const { return t_; }
  void set_steps(std::int64_t t) { t_ = t; }
  std::vector<Matrix<T>>& first_moments() { return m_; }
  std::vector<Matrix<T>>& second_moments() { return v_; }

 private:
  AdamConfig config_;
  std::int64_t t_ = 0;
  std::vector<Matrix<T>> m_;
  std::vector<Matrix<T>> v_;
};

/// The global L2 norm of all gradients.
template <class T>
double grad_norm(const ParamList<T>& params);

/// The factor that clip_grad_norm would scale the gradients by, given their norm (1 when
/// norm <= max_norm): for Adam::step, which folds it in instead of a pass over the gradients.
template <class T>
T clip_scale(double norm, double max_norm) {
  return norm > max_norm ? static_cast<T>(max_norm / (norm + 1e-6)) : T{1};
}

/// Scales all gradients so that their global norm is at most max_norm (PyTorch
/// clip_grad_norm_: scale = max_norm / (norm + 1e-6) when norm > max_norm). Returns the norm
/// before clipping.
template <class T>
double clip_grad_norm(const ParamList<T>& params, double max_norm);

}  // namespace cosearch::learning
