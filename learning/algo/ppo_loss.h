#pragma once

#include <algorithm>
#include <cmath>

namespace cosearch::learning {

/// PPO's clipped surrogate for one sample (Schulman et al. 2017), as a loss:
/// L = -min(rho A, clip(rho, 1-eps, 1+eps) A), rho = exp(logp - old_logp). Writes dL/dlogp
/// (the clipped branch is flat wherever it is the smaller one).
inline double clipped_surrogate_loss(double logp, double old_logp, double advantage,
                                     double clip, double* dlogp) {
  const double rho = std::exp(logp - old_logp);
  const double s1 = rho * advantage;
  const double s2 = std::clamp(rho, 1 - clip, 1 + clip) * advantage;
  *dlogp = s1 <= s2 ? -s1 : 0.0;  // d(rho A)/dlogp = rho A
  return -std::min(s1, s2);
}

/// Huber loss with threshold d (d = 0: e^2 / 2, official MAPPO's mse_loss).
inline double huber_loss(double e, double d) {
  if (d <= 0) return 0.5 * e * e;
  const double a = std::abs(e);
  return a <= d ? 0.5 * e * e : d * (a - 0.5 * d);
}
/// d huber_loss / de.
inline double huber_grad(double e, double d) { return d <= 0 ? e : std::clamp(e, -d, d); }

/// Official MAPPO's clipped value loss for one sample: with v_c = old_v + clamp(v - old_v,
/// -eps, eps), L = max(huber(target - v), huber(target - v_c)) (or huber(target - v) when
/// not clipping). Writes dL/dv.
inline double clipped_value_loss(double v, double old_v, double target, double clip,
                                 double huber_delta, bool clip_value, double* dv) {
  const double vc = old_v + std::clamp(v - old_v, -clip, clip);
  const double eo = target - v;
  const double ec = target - vc;
  const double lo = huber_loss(eo, huber_delta);
  const double lc = huber_loss(ec, huber_delta);
  if (!clip_value || lo >= lc) {
    *dv = -huber_grad(eo, huber_delta);
    return lo;
  }
  *dv = std::abs(v - old_v) < clip ? -huber_grad(ec, huber_delta) : 0.0;
  return lc;
}

}  // namespace cosearch::learning
