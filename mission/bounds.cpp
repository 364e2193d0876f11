#include "mission/bounds.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <vector>

namespace cosearch::mission {
namespace {

int ceil_div(long a, long b) { return static_cast<int>((a + b - 1) / b); }

// The exact minimum makespan of the tour model of CompletionBounds::tour.
int tour_bound(std::span<const Cell> nodes, std::span<const int> need, std::span<const Cell> starts,
               int reach) {
  const int n = static_cast<int>(nodes.size());
  if (n == 0) return 0;
  const std::uint32_t full = (1U << n) - 1;
  const std::size_t states = std::size_t{1} << n;
  // cost[i][S]: fewest cycles (last watch cycle + 1) for UAV i to watch every target of S.
  std::vector<std::vector<int>> cost(starts.size(), std::vector<int>(states, INT_MAX));
  std::vector<int> f(states * static_cast<std::size_t>(n));
  for (std::size_t u = 0; u < starts.size(); ++u) {
    std::fill(f.begin(), f.end(), INT_MAX);
    for (int j = 0; j < n; ++j) {
      // First look at cycle max(0, d - reach); `need` looks on consecutive cycles at best.
      const int first = std::max(0, chebyshev(starts[u], nodes[j]) - reach);
      f[(std::size_t{1} << j) * n + j] = first + need[j] - 1;
    }
    for (std::uint32_t s = 1; s <= full; ++s) {
      for (int j = 0; j < n; ++j) {
        const int e = f[std::size_t{s} * n + j];
        if (e == INT_MAX) continue;
        cost[u][s] = std::min(cost[u][s], e + 1);
        for (int k = 0; k < n; ++k) {
          if (s & (1U << k)) continue;
          // From within `reach` of j to within `reach` of k, and never two targets in one
          // cycle (a footprint holds at most one target centre).
          const int first = e + std::max(1, chebyshev(nodes[j], nodes[k]) - 2 * reach);
          int& slot = f[std::size_t{s | (1U << k)} * n + k];
          slot = std::min(slot, first + need[k] - 1);
        }
      }
    }
    cost[u][0] = 0;
  }
  // best[S]: min over splits of S among the UAVs so far of the largest cost.
  std::vector<int> best = cost[0];
  std::vector<int> next(states);
  for (std::size_t u = 1; u < starts.size(); ++u) {
    for (std::uint32_t s = 0; s <= full; ++s) {
      int b = std::min(best[s], cost[u][s]);
      for (std::uint32_t t = (s - 1) & s; t > 0; t = (t - 1) & s) {  // t: UAV u's share
        b = std::min(b, std::max(best[s ^ t], cost[u][t]));
      }
      next[s] = b;
    }
    best.swap(next);
  }
  return best[full];
}

}  // namespace

int CompletionBounds::best() const {
  return std::max({look_count, confirmation, reach, tour.value_or(0)});
}

int looks_needed(double q, bool target, const TpmModel& m) {
  int k = 0;
  while (!is_resolved(q, m) && k < 10000) {
    q = log_odds_update(q, target ? 1 : 0, m);
    ++k;
  }
  return k;
}

CompletionBounds completion_bounds(const Tpm& initial, const TargetLayout& truth,
                                   std::span<const Cell> starts, const Footprint& footprint,
                                   const TpmModel& model) {
  CompletionBounds b;
  const Grid& g = initial.grid;
  const long uavs = static_cast<long>(starts.size());
  if (uavs == 0) return b;
  long looks = 0, target_looks = 0;
  std::vector<Cell> nodes;
  std::vector<int> need;
  for (int idx = 0; idx < g.cells(); ++idx) {
    const bool target = truth.is_target[static_cast<std::size_t>(idx)] != 0;
    const int k = looks_needed(initial.q[static_cast<std::size_t>(idx)], target, model);
    if (k == 0) continue;
    looks += k;
    const Cell c = g.cell(idx);
    int first = INT_MAX;
    for (Cell s : starts) first = std::min(first, std::max(0, chebyshev(s, c) - footprint.reach));
    b.reach = std::max(b.reach, first + ceil_div(k, uavs));
    if (target) {
      target_looks += k;
      nodes.push_back(c);
      need.push_back(k);
    }
  }
  if (looks == 0) return b;
  b.look_count = ceil_div(looks, uavs * static_cast<long>(footprint.offsets.size()));
  // Most targets one footprint can hold, over every UAV position.
  int per_fp = 1;
  for (int idx = 0; idx < g.cells(); ++idx) {
    const Cell at = g.cell(idx);
    int n = 0;
    for (Cell o : footprint.offsets) {
      const Cell c{at.x + o.x, at.y + o.y};
      n += g.contains(c) && truth.is_target[static_cast<std::size_t>(g.index(c))] ? 1 : 0;
    }
    per_fp = std::max(per_fp, n);
  }
  b.confirmation = target_looks == 0 ? 0 : ceil_div(target_looks, uavs * per_fp);
  if (nodes.size() <= 16 && per_fp == 1) b.tour = tour_bound(nodes, need, starts, footprint.reach);
  return b;
}

}  // namespace cosearch::mission
