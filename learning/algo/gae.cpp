#include "learning/algo/gae.h"

#include "core/assert.h"

namespace cosearch::learning {

void compute_gae(std::span<const float> reward, std::span<const float> value,
                 std::span<const float> next_value, std::span<const std::uint8_t> terminated,
                 std::span<const std::uint8_t> truncated, double gamma, double lambda,
                 std::span<float> advantage, std::span<float> returns) {
  const std::size_t n = reward.size();
  COSEARCH_ASSERT(value.size() == n && next_value.size() == n && terminated.size() == n &&
                      truncated.size() == n && advantage.size() == n && returns.size() == n,
                  "compute_gae: span lengths differ");
  double gae = 0;
  for (std::size_t k = n; k-- > 0;) {
    const bool term = terminated[k] != 0;
    const bool ended = term || truncated[k] != 0;
    const double v_next = term ? 0.0 : static_cast<double>(next_value[k]);
    const double delta = reward[k] + gamma * v_next - value[k];
    gae = delta + (ended ? 0.0 : gamma * lambda * gae);
    advantage[k] = static_cast<float>(gae);
    returns[k] = static_cast<float>(gae + value[k]);
  }
}

}  // namespace cosearch::learning
