#pragma once

#include "learning/nn/net.h"

namespace cosearch::learning {

/// QMIX's monotonic mixing network (Rashid et al. 2018): Q_tot = elu(q^T W1 + b1) w_f + V(s),
/// with W1 = |hyper_w1(s)| (N x embed), b1 = hyper_b1(s), w_f = |hyper_wf(s)| and
/// V(s) a two-layer net, so dQ_tot/dq_i >= 0. Hypernetworks of two layers (hypernet_embed
/// hidden units), as pymarl's hypernet_layers = 2.
template <class T>
class Mixer {
 public:
  struct Cache {
    typename Net<T>::Cache w1, b1, wf, v;
    Matrix<T> pre;     // (B, E) q^T W1 + b1
    Matrix<T> hidden;  // (B, E) elu(pre)
    // Backward workspaces: dL/d of each hypernetwork's output (reused between calls).
    Matrix<T> dw1, db1, dwf, dv;
  };

  Mixer() = default;
  Mixer(int num_agents, int state_dim, int embed = 32, int hypernet_embed = 64);
  void init(Rng& rng);

  /// q (B, N) agent values, s (B, state_dim) states -> q_tot (B, 1) in cache-held out.
  void forward(CRef<T> q, CRef<T> s, Cache& c, Matrix<T>& q_tot) const;
  /// From dL/dq_tot (B, 1): sets the parameter gradients and writes dL/dq (B, N).
  void backward(CRef<T> q, CRef<T> s, Cache& c, CRef<T> dq_tot, Matrix<T>& dq);
  ParamList<T> params();
  void copy_weights_from(const Mixer& other);

 private:
  int n_ = 0;
  int embed_ = 0;
  Net<T> hyper_w1_, hyper_b1_, hyper_wf_, v_;
};

}  // namespace cosearch::learning
