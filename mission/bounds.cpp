#include "mission/bounds.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

namespace cosearch::mission {
namespace {

int ceil_div(long a, long b) { return static_cast<int>((a + b - 1) / b); }

// The tour model's first look at `node` from `start`: at cycle max(0, d - reach), since the
// footprint sees `reach` cells around the UAV; `need` looks follow on consecutive cycles at best.
int first_look(Cell start, Cell node, int reach) {
  return std::max(0, chebyshev(start, node) - reach);
}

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
  constexpr std::size_t kW = kMaxNodes;  // row width of the tables: one lane per node
  const std::uint32_t full = (1U << n) - 1;
  const std::size_t states = std::size_t{1} << n;
  // A route's makespan is additive: the first look at its first node (the only term that
  // depends on the UAV's start), then per node its need - 1 and per flight between nodes
  // hop = max(1, Chebyshev - 2 reach). So one table, independent of the start, serves every
  // UAV: from_[S][j] = the least cycles from the first look at j to the end of the last watch
  // over the orders of S that start at j (kFar for j outside S). Sums of two kFar stay in int.
  hop_.assign(kW * kW, 0);
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < n; ++k) {
      hop_[static_cast<std::size_t>(j) * kW + static_cast<std::size_t>(k)] = std::max(
          1, chebyshev(nodes[static_cast<std::size_t>(j)], nodes[static_cast<std::size_t>(k)]) -
                 2 * reach);
    }
  }
  from_.assign(states * kW, kFar);
  for (std::uint32_t s = 1; s <= full; ++s) {
    int* row = from_.data() + std::size_t{s} * kW;
    for (std::uint32_t js = s; js != 0; js &= js - 1) {  // j: the nodes of s, watched first
      const int j = std::countr_zero(js);
      const std::uint32_t rest = s ^ (1U << j);
      int m = 0;
      if (rest != 0) {
        const int* after = from_.data() + std::size_t{rest} * kW;  // kFar outside rest
        const int* h = hop_.data() + static_cast<std::size_t>(j) * kW;
        m = kFar;
        for (std::size_t k = 0; k < kW; ++k) m = std::min(m, h[k] + after[k]);
      }
      row[j] = need[static_cast<std::size_t>(j)] - 1 + m;
    }
  }
  // cost_[u][S]: UAV u's makespan for S, the best first node of S from its start.
  cost_.assign(uavs * states, 0);
  first_.resize(kW);
  for (std::size_t u = 0; u < uavs; ++u) {
    std::fill(first_.begin(), first_.end(), 0);
    for (int j = 0; j < n; ++j) {
      first_[static_cast<std::size_t>(j)] =
          first_look(starts[u], nodes[static_cast<std::size_t>(j)], reach);
    }
    int* cost = cost_.data() + u * states;
    for (std::uint32_t s = 1; s <= full; ++s) {
      const int* row = from_.data() + std::size_t{s} * kW;
      int m = kFar;
      for (std::size_t k = 0; k < kW; ++k) m = std::min(m, first_[k] + row[k]);
      cost[s] = m + 1;
    }
  }
  // best[S]: min over splits of S among the UAVs so far of the largest cost; share_ records
  // the part of S that UAV u takes in it.
  // Among splits of equal makespan the smaller sum of the UAVs' costs wins, UAV by UAV (the
  // tie-break that keeps UAVs off the critical path busy, though not always the least sum
  // over all splits of that makespan; the makespan, the bound, is exact).
  //
  // The stage before the last UAV's needs best[S] only where the last UAV can take the rest,
  // full \ S, within the optimum: a split of any other S has a larger makespan and loses. So
  // with `bound` the makespan of a feasible split, at least the optimum, the S whose rest the
  // last UAV cannot do within it are skipped (their best[S] stays out of reach). The result is
  // the same split as without the skip, ties included: only strictly worse splits are left out.
  const int bound = skip_ && uavs >= 3 ? feasible_makespan(n, uavs, states) : INT_MAX;
  share_.assign(uavs * states, 0);
  best_.assign(cost_.begin(), cost_.begin() + static_cast<std::ptrdiff_t>(states));
  sum_.assign(best_.begin(), best_.end());
  next_.resize(states);
  next_sum_.resize(states);
  for (std::size_t u = 1; u < uavs; ++u) {
    const int* cost = cost_.data() + u * states;
    std::uint32_t* share = share_.data() + u * states;
    const int* last = u + 2 == uavs ? cost_.data() + (u + 1) * states : nullptr;
    // The last UAV only needs the whole set's split.
    for (std::uint32_t s = u + 1 == uavs ? full : 0; s <= full; ++s) {
      if (last != nullptr && last[full ^ s] > bound) {
        next_[s] = INT_MAX;
        next_sum_[s] = kFarSum;
        continue;
      }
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
  // The routes: peel each UAV's share off, last UAV first, and order it.
  std::uint32_t rest = full;
  for (std::size_t u = uavs; u-- > 0;) {
    const std::uint32_t mine = u == 0 ? rest : share_[u * states + rest];
    rest ^= mine;
    if (mine != 0) order_share(mine, nodes, need, starts[u], reach, tour_.routes[u]);
  }
  return tour_;
}

// The makespan of a feasible split, from cost_: each node to the UAV that starts nearest it
// (by its cost alone), then single moves of a node to another UAV while they lower the
// (makespan, sum of costs) pair. An upper bound on the optimum, cheap beside the split.
int TeamTourPlanner::feasible_makespan(int n, std::size_t uavs, std::size_t states) {
  sets_.assign(uavs, 0);
  for (int j = 0; j < n; ++j) {
    std::size_t at = 0;
    for (std::size_t u = 1; u < uavs; ++u) {
      if (cost_[u * states + (1U << j)] < cost_[at * states + (1U << j)]) at = u;
    }
    sets_[at] |= 1U << j;
  }
  auto score = [&](std::size_t a, std::uint32_t sa, std::size_t b, std::uint32_t sb) {
    int m = 0;
    long sum = 0;
    for (std::size_t u = 0; u < uavs; ++u) {
      const std::uint32_t set = u == a ? sa : u == b ? sb : sets_[u];
      const int c = cost_[u * states + set];
      m = std::max(m, c);
      sum += c;
    }
    return std::pair{m, sum};
  };
  auto now = score(uavs, 0, uavs, 0);
  for (bool moved = true; moved;) {
    moved = false;
    for (int j = 0; j < n; ++j) {
      const std::uint32_t bit = 1U << j;
      std::size_t from = 0;
      while ((sets_[from] & bit) == 0) ++from;
      for (std::size_t to = 0; to < uavs; ++to) {
        if (to == from) continue;
        const auto next = score(from, sets_[from] ^ bit, to, sets_[to] | bit);
        if (next < now) {
          sets_[from] ^= bit;
          sets_[to] |= bit;
          now = next;
          moved = true;
          break;
        }
      }
    }
  }
  return now.first;
}

// The order of one UAV's share: dynamic programming forward from the UAV's start over the
// subsets of the share only (2^m m^2 for m nodes), f[S][j] = the earliest end of the last
// watch of S at j. Ties keep the first predecessor and the first end node by node index.
void TeamTourPlanner::order_share(std::uint32_t mine, std::span<const Cell> nodes,
                                  std::span<const int> need, Cell start, int reach,
                                  std::vector<int>& route) {
  ids_.clear();
  for (std::uint32_t js = mine; js != 0; js &= js - 1) ids_.push_back(std::countr_zero(js));
  const std::size_t m = ids_.size();
  const std::uint32_t all = (1U << m) - 1;
  const std::size_t cells = (std::size_t{1} << m) * m;
  f_.assign(cells, INT_MAX);
  parent_.assign(cells, -1);
  auto node = [&](std::size_t j) { return static_cast<std::size_t>(ids_[j]); };
  for (std::size_t j = 0; j < m; ++j) {
    f_[(std::size_t{1} << j) * m + j] =
        first_look(start, nodes[node(j)], reach) + need[node(j)] - 1;
  }
  for (std::uint32_t s = 1; s <= all; ++s) {
    for (std::uint32_t js = s; js != 0; js &= js - 1) {
      const auto j = static_cast<std::size_t>(std::countr_zero(js));
      const int e = f_[std::size_t{s} * m + j];
      for (std::uint32_t ks = all & ~s; ks != 0; ks &= ks - 1) {
        const auto k = static_cast<std::size_t>(std::countr_zero(ks));
        // From within `reach` of j to within `reach` of k, and never two targets in one
        // cycle (a footprint holds at most one target centre).
        const int end = e + hop_[node(j) * kMaxNodes + node(k)] + need[node(k)] - 1;
        const std::size_t to = std::size_t{s | (1U << k)} * m + k;
        if (end < f_[to]) {
          f_[to] = end;
          parent_[to] = static_cast<std::int16_t>(j);
        }
      }
    }
  }
  std::size_t j = 0;
  for (std::size_t k = 1; k < m; ++k) {
    if (f_[std::size_t{all} * m + k] < f_[std::size_t{all} * m + j]) j = k;
  }
  route.clear();
  for (std::uint32_t s = all;;) {
    route.push_back(ids_[j]);
    const int prev = parent_[std::size_t{s} * m + j];
    s ^= 1U << j;
    if (prev < 0) break;
    j = static_cast<std::size_t>(prev);
  }
  std::reverse(route.begin(), route.end());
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
