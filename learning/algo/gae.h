#pragma once

#include <cstdint>
#include <span>

namespace cosearch::learning {

/// Generalised advantage estimation (Schulman et al. 2016) over one agent's T steps:
///   delta_t = r_t + gamma * V'_t - V_t,  V'_t = 0 if terminated_t else next_value_t;
///   A_t = delta_t + gamma * lambda * c_t * A_{t+1},  c_t = 0 if the episode ended at t
///   (terminated or truncated), else 1;  returns_t = A_t + V_t.
/// Truncation bootstraps from the critic's value of the final observation (next_value_t);
/// termination does not. next_value of the last step bootstraps the rollout's end.
/// All spans have length T; values in the reward's (denormalised) scale.
void compute_gae(std::span<const float> reward, std::span<const float> value,
                 std::span<const float> next_value, std::span<const std::uint8_t> terminated,
                 std::span<const std::uint8_t> truncated, double gamma, double lambda,
                 std::span<float> advantage, std::span<float> returns);

}  // namespace cosearch::learning
