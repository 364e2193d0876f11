#include "learning/algo/mixer.h"

#include <cmath>

namespace cosearch::learning {

template <class T>
Mixer<T>::Mixer(int num_agents, int state_dim, int embed, int hypernet_embed)
    : n_{num_agents},
      embed_{embed},
      hyper_w1_{NetSpec{
          .input_dim = state_dim, .hidden = {hypernet_embed}, .output_dim = num_agents * embed}},
      hyper_b1_{NetSpec{.input_dim = state_dim, .hidden = {}, .output_dim = embed}},
      hyper_wf_{NetSpec{.input_dim = state_dim, .hidden = {hypernet_embed}, .output_dim = embed}},
      v_{NetSpec{.input_dim = state_dim, .hidden = {embed}, .output_dim = 1}} {}

template <class T>
void Mixer<T>::init(Rng& rng) {
  hyper_w1_.init(rng);
  hyper_b1_.init(rng);
  hyper_wf_.init(rng);
  v_.init(rng);
}

template <class T>
void Mixer<T>::forward(CRef<T> q, CRef<T> s, Cache& c, Matrix<T>& q_tot) const {
  const Eigen::Index batch = q.rows();
  hyper_w1_.forward(s, c.w1);
  hyper_b1_.forward(s, c.b1);
  hyper_wf_.forward(s, c.wf);
  v_.forward(s, c.v);
  c.pre.resize(batch, embed_);
  c.hidden.resize(batch, embed_);
  q_tot.resize(batch, 1);
  for (Eigen::Index b = 0; b < batch; ++b) {
    T total = c.v.out(b, 0);
    for (int e = 0; e < embed_; ++e) {
      T pre = c.b1.out(b, e);
      for (int i = 0; i < n_; ++i) pre += q(b, i) * std::abs(c.w1.out(b, i * embed_ + e));
      const T h = pre > 0 ? pre : std::expm1(pre);  // elu, alpha = 1
      c.pre(b, e) = pre;
      c.hidden(b, e) = h;
      total += h * std::abs(c.wf.out(b, e));
    }
    q_tot(b, 0) = total;
  }
}

template <class T>
void Mixer<T>::backward(CRef<T> q, CRef<T> s, Cache& c, CRef<T> dq_tot, Matrix<T>& dq) {
  const Eigen::Index batch = q.rows();
  Matrix<T>& dw1 = c.dw1;
  Matrix<T>& db1 = c.db1;
  Matrix<T>& dwf = c.dwf;
  Matrix<T>& dv = c.dv;
  dw1.resize(batch, n_ * embed_);
  db1.resize(batch, embed_);
  dwf.resize(batch, embed_);
  dv.resize(batch, 1);
  dq.setZero(batch, n_);
  auto sign = [](T x) { return x > 0 ? T{1} : (x < 0 ? T{-1} : T{0}); };
  for (Eigen::Index b = 0; b < batch; ++b) {
    const T g = dq_tot(b, 0);
    dv(b, 0) = g;
    for (int e = 0; e < embed_; ++e) {
      const T wf_raw = c.wf.out(b, e);
      dwf(b, e) = g * c.hidden(b, e) * sign(wf_raw);
      const T pre = c.pre(b, e);
      const T dpre = g * std::abs(wf_raw) * (pre > 0 ? T{1} : std::exp(pre));
      db1(b, e) = dpre;
      for (int i = 0; i < n_; ++i) {
        const T w_raw = c.w1.out(b, i * embed_ + e);
        dq(b, i) += dpre * std::abs(w_raw);
        dw1(b, i * embed_ + e) = dpre * q(b, i) * sign(w_raw);
      }
    }
  }
  hyper_w1_.backward(s, c.w1, dw1);
  hyper_b1_.backward(s, c.b1, db1);
  hyper_wf_.backward(s, c.wf, dwf);
  v_.backward(s, c.v, dv);
}

template <class T>
ParamList<T> Mixer<T>::params() {
  ParamList<T> out;
  for (Net<T>* n : {&hyper_w1_, &hyper_b1_, &hyper_wf_, &v_}) {
    for (Param<T>* p : n->params()) out.push_back(p);
  }
  return out;
}

template <class T>
void Mixer<T>::copy_weights_from(const Mixer& o) {
  hyper_w1_.copy_weights_from(o.hyper_w1_);
  hyper_b1_.copy_weights_from(o.hyper_b1_);
  hyper_wf_.copy_weights_from(o.hyper_wf_);
  v_.copy_weights_from(o.v_);
}

template class Mixer<float>;
template class Mixer<double>;

}  // namespace cosearch::learning
