#include "mission/bounds.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace cosearch::mission {
namespace {

int ceil_div(long a, long b) { return static_cast<int>((a + b - 1) / b); }

}  // namespace

const TeamTour& TeamTourPlanner::plan(std::span<const Cell> nodes, std::span<const int> need,
                                      std::span<const Cell> starts, int reach) {
  const int n = static_cast<int>(nodes.size());
  if (n > kMaxNodes || need.size() != nodes.size()) {
    throw std::invalid_argument("TeamTourPlanner: at most 16 nodes, one need per node");
  }
  const std::size_t uavs = starts.size();
  tour_.routes.assign(uavs, {});
  tour_.makespan = 0;
  if (n == 0 || uavs == 0) return tour_;
  const std::uint32_t full = (1U << n) - 1;
  const std::size_t states = std::size_t{1} << n;
  const std::size_t un = static_cast<std::size_t>(n);
  f_.assign(uavs * states * un, INT_MAX);
  parent_.assign(uavs * states * un, -1);
  cost_.assign(uavs * states, INT_MAX);
  share_.assign(uavs * states, 0);
  for (std::size_t u = 0; u < uavs; ++u) {
    int* f = f_.data() + u * states * un;
    std::int16_t* par = parent_.data() + u * states * un;
    int* cost = cost_.data() + u * states;
    for (int j = 0; j < n; ++j) {
      // First look at cycle max(0, d - reach); `need` looks on consecutive cycles at best.
      const int first =
          std::max(0, chebyshev(starts[u], nodes[static_cast<std::size_t>(j)]) - reach);
      f[(std::size_t{1} << j) * un + static_cast<std::size_t>(j)] =
          first + need[static_cast<std::size_t>(j)] - 1;
    }
    for (std::uint32_t s = 1; s <= full; ++s) {
      for (std::uint32_t js = s; js != 0; js &= js - 1) {  // j: the nodes of s
        const int j = std::countr_zero(js);
        const int e = f[std::size_t{s} * un + static_cast<std::size_t>(j)];
        if (e == INT_MAX) continue;
        cost[s] = std::min(cost[s], e + 1);
        for (std::uint32_t ks = full & ~s; ks != 0; ks &= ks - 1) {  // k: the nodes not in s
          const int k = std::countr_zero(ks);
          // From within `reach` of j to within `reach` of k, and never two targets in one
          // cycle (a footprint holds at most one target centre).
          const int first = e + std::max(1, chebyshev(nodes[static_cast<std::size_t>(j)],
                                                      nodes[static_cast<std::size_t>(k)]) -
                                                2 * reach);
          const std::size_t to = std::size_t{s | (1U << k)} * un + static_cast<std::size_t>(k);
          if (first + need[static_cast<std::size_t>(k)] - 1 < f[to]) {
            f[to] = first + need[static_cast<std::size_t>(k)] - 1;
            par[to] = static_cast<std::int16_t>(j);
          }
        }
      }
    }
    cost[0] = 0;
  }
  // best[S]: min over splits of S among the UAVs so far of the largest cost; share_ records
  // the part of S that UAV u takes in it.
  // Among splits of equal makespan the smaller sum of the UAVs' costs wins (the tie-break
  // that keeps UAVs off the critical path busy; the makespan, the bound, is unchanged).
  best_.assign(cost_.begin(), cost_.begin() + static_cast<std::ptrdiff_t>(states));
  sum_.assign(best_.begin(), best_.end());
  next_.resize(states);
  next_sum_.resize(states);
  for (std::size_t u = 1; u < uavs; ++u) {
    const int* cost = cost_.data() + u * states;
    std::uint32_t* share = share_.data() + u * states;
    // The last UAV only needs the whole set's split.
    for (std::uint32_t s = u + 1 == uavs ? full : 0; s <= full; ++s) {
      int b = best_[s];
      long bs = sum_[s];
      std::uint32_t mine = 0;
      auto consider = [&](int m, long sum, std::uint32_t t) {
        if (m < b || (m == b && sum < bs)) {
          b = m;
          bs = sum;
          mine = t;
        }
      };
      if (s != 0) consider(cost[s], cost[s], s);
      for (std::uint32_t t = (s - 1) & s; t > 0; t = (t - 1) & s) {  // t: UAV u's share
        consider(std::max(best_[s ^ t], cost[t]), sum_[s ^ t] + cost[t], t);
      }
      next_[s] = b;
      next_sum_[s] = bs;
      share[s] = mine;
    }
    best_.swap(next_);
    sum_.swap(next_sum_);
  }
  tour_.makespan = best_[full];
  // The routes: peel each UAV's share off, last UAV first, then walk its parents back.
  std::uint32_t rest = full;
  for (std::size_t u = uavs; u-- > 0;) {
    const std::uint32_t mine = u == 0 ? rest : share_[u * states + rest];
    rest ^= mine;
    if (mine == 0) continue;
    const int* f = f_.data() + u * states * un;
    const std::int16_t* par = parent_.data() + u * states * un;
    int j = -1;
    for (int k = 0; k < n; ++k) {
      const int e = f[std::size_t{mine} * un + static_cast<std::size_t>(k)];
      if (e != INT_MAX && (j < 0 || e < f[std::size_t{mine} * un + static_cast<std::size_t>(j)]))
        j = k;
    }
    std::vector<int>& route = tour_.routes[u];
    for (std::uint32_t s = mine; j >= 0;) {
      route.push_back(j);
      const int prev = par[std::size_t{s} * un + static_cast<std::size_t>(j)];
      s ^= 1U << j;
      j = prev;
    }
    std::reverse(route.begin(), route.end());
  }
  return tour_;
}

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
  if (nodes.size() <= TeamTourPlanner::kMaxNodes && per_fp == 1) {
    TeamTourPlanner planner;
    b.tour = planner.plan(nodes, need, starts, footprint.reach).makespan;
  }
  return b;
}

}  // namespace cosearch::mission
