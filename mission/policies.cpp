#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "des/error.h"
#include "mission/bounds.h"
#include "mission/policy.h"

namespace cosearch::mission {
namespace {

constexpr double kGainEpsilon = 1e-12;

// Headings in the order ties are broken: straight on, then 45 degrees left (counter-
// clockwise), 45 right, 90 left, 90 right, 135 left, 135 right, reverse.
std::array<int, kHeadingCount> preference_order(int last_heading) {
  static constexpr std::array<int, kHeadingCount> kTurns = {0, 1, -1, 2, -2, 3, -3, 4};
  std::array<int, kHeadingCount> out{};
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k] = ((last_heading + kTurns[k]) % kHeadingCount + kHeadingCount) % kHeadingCount;
  }
  return out;
}

bool counts(double q, const TpmModel& m) { return !m.freeze_resolved || !is_resolved(q, m); }

// Per-decision bookkeeping shared by the policies: the cells the next footprints of UAVs that
// already decided will take, and the cells they steer for.
class Claims {
 public:
  void begin(const Grid& g) {
    if (mark_.size() != static_cast<std::size_t>(g.cells())) {
      mark_.assign(static_cast<std::size_t>(g.cells()), 0);
      targets_.reserve(static_cast<std::size_t>(g.cells()));
      epoch_ = 0;
    }
    ++epoch_;
    targets_.clear();
  }
  bool taken(int cell) const { return mark_[static_cast<std::size_t>(cell)] == epoch_; }
  void take_footprint(const SearchView& v, Cell at) {
    for (Cell o : v.footprint.offsets) {
      const Cell c{at.x + o.x, at.y + o.y};
      if (v.grid.contains(c)) mark_[static_cast<std::size_t>(v.grid.index(c))] = epoch_;
    }
  }
  void add_target(Cell c) { targets_.push_back(c); }
  bool near_target(Cell c, int radius) const {
    for (Cell t : targets_) {
      if (chebyshev(c, t) <= radius) return true;
    }
    return false;
  }

 private:
  std::vector<std::uint64_t> mark_;
  std::uint64_t epoch_ = 0;
  std::vector<Cell> targets_;
};

// Uncertainty the footprint at `at` would observe, over cells nobody claimed and that can
// still change (and, with a `focus`, that lie within the footprint's reach of it). Reads the GTPM
// and its cached u: at decision time every LTPM equals the GTPM.
double footprint_gain(const SearchView& v, Cell at, const Claims& claims,
                      const Cell* focus = nullptr) {
  double gain = 0.0;
  for (Cell o : v.footprint.offsets) {
    const Cell c{at.x + o.x, at.y + o.y};
    if (!v.grid.contains(c)) continue;
    if (focus != nullptr && chebyshev(c, *focus) > v.footprint.reach) continue;
    const auto idx = static_cast<std::size_t>(v.grid.index(c));
    if (!claims.taken(static_cast<int>(idx)) && counts(v.gtpm.q[idx], v.model)) {
      gain += v.uncertainty[idx];
    }
  }
  return gain;
}

// The allowed action that points most nearly at `target` (cosine of the step against the
// bearing); ties go to the nearer next cell, then to the preference order. Hover when nothing
// else is allowed.
Action steer(const SearchView& v, std::size_t i, Cell target) {
  const UavState& u = v.uavs[i];
  const ActionMask mask = v.masks[i];
  const double bx = target.x - u.cell.x;
  const double by = target.y - u.cell.y;
  const double bn = std::sqrt(bx * bx + by * by);
  Action best = kHover;
  double best_cos = -2.0;
  int best_d2 = 0;
  for (int d : preference_order(u.last_heading)) {
    if (!mask.allows(static_cast<Action>(d))) continue;
    const Cell s = kHeadingSteps[static_cast<std::size_t>(d)];
    const double cosine =
        bn > 0.0 ? (s.x * bx + s.y * by) / (std::sqrt(s.x * s.x + s.y * s.y) * bn) : 1.0;
    const Cell n = step(u.cell, d);
    const int d2 = (n.x - target.x) * (n.x - target.x) + (n.y - target.y) * (n.y - target.y);
    if (cosine > best_cos + 1e-12 || (std::fabs(cosine - best_cos) <= 1e-12 && d2 < best_d2)) {
      best = static_cast<Action>(d);
      best_cos = cosine;
      best_d2 = d2;
    }
  }
  return best;
}

// The nearest cell (Chebyshev, then Euclidean, then index) unresolved in the GTPM and
// away from other UAVs' claims and targets; ignoring those when nothing else is left. False
// when the map has no unresolved cell.
bool nearest_unresolved(const SearchView& v, Cell from, const Claims& claims, Cell& out) {
  const int avoid = 2 * v.footprint.reach;
  const std::span<const int> cells = v.unresolved;
  for (int pass = 0; pass < 2; ++pass) {
    bool found = false;
    int best_cheb = 0, best_d2 = 0;
    for (int idx : cells) {
      const Cell c = v.grid.cell(idx);
      if (pass == 0 && (claims.taken(idx) || claims.near_target(c, avoid))) continue;
      const int cheb = chebyshev(c, from);
      const int d2 = (c.x - from.x) * (c.x - from.x) + (c.y - from.y) * (c.y - from.y);
      if (!found || cheb < best_cheb || (cheb == best_cheb && d2 < best_d2)) {
        found = true;
        best_cheb = cheb;
        best_d2 = d2;
        out = c;
      }
    }
    if (found) return true;
  }
  return false;
}

// First allowed action in preference order (hover if that is all).
Action first_allowed(const SearchView& v, std::size_t i) {
  for (int d : preference_order(v.uavs[i].last_heading)) {
    if (v.masks[i].allows(static_cast<Action>(d))) return static_cast<Action>(d);
  }
  return kHover;
}

// One greedy decision for UAV i: the allowed heading whose next footprint holds the most
// unclaimed uncertainty; with no gain anywhere, steer for the nearest unresolved cell nobody
// else is heading for. With a `focus` cell, only the cells within the footprint's reach of it
// count, and with no gain there the UAV steers for it. Claims the chosen next footprint.
Action greedy_decision(const SearchView& v, std::size_t i, Claims& claims,
                       const Cell* focus = nullptr) {
  const UavState& u = v.uavs[i];
  Action best = kHover;
  double best_gain = 0.0;
  for (int d : preference_order(u.last_heading)) {
    if (!v.masks[i].allows(static_cast<Action>(d))) continue;
    const double g = footprint_gain(v, step(u.cell, d), claims, focus);
    if (g > best_gain + kGainEpsilon) {
      best = static_cast<Action>(d);
      best_gain = g;
    }
  }
  if (best_gain <= kGainEpsilon) {
    Cell target;
    if (focus != nullptr) {
      best = steer(v, i, *focus);
    } else if (nearest_unresolved(v, u.cell, claims, target)) {
      best = steer(v, i, target);
      claims.add_target(target);
    } else {
      best = first_allowed(v, i);
    }
  }
  const Cell next = best == kHover ? u.cell : step(u.cell, best);
  claims.take_footprint(v, next);
  return best;
}

class GreedyPolicy final : public SearchPolicy {
 public:
  void choose(const SearchView& v, std::span<Action> out) override {
    claims_.begin(v.grid);
    for (std::size_t i = 0; i < v.uavs.size(); ++i) out[i] = greedy_decision(v, i, claims_);
  }

 private:
  Claims claims_;
};

// Follows a list of waypoints per UAV, then cleans up greedily so it always finishes.
class WaypointPolicy : public SearchPolicy {
 public:
  void begin_episode(const SearchView& v) override {
    const std::size_t n = v.uavs.size();
    routes_.assign(n, {});
    next_.assign(n, 0);
    stuck_.assign(n, 0);
    // The bounding region of the unresolved cells.
    int x0 = v.grid.nx, x1 = -1, y0 = v.grid.ny, y1 = -1;
    for (int idx = 0; idx < v.grid.cells(); ++idx) {
      if (is_resolved(v.gtpm.q[static_cast<std::size_t>(idx)], v.model)) continue;
      const Cell c = v.grid.cell(idx);
      x0 = std::min(x0, c.x);
      x1 = std::max(x1, c.x);
      y0 = std::min(y0, c.y);
      y1 = std::max(y1, c.y);
    }
    if (x1 < 0) return;
    // One vertical strip per UAV, assigned west to east by start x (ties: index).
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return v.uavs[a].cell.x < v.uavs[b].cell.x;
    });
    const int width = x1 - x0 + 1;
    for (std::size_t k = 0; k < n; ++k) {
      const int sx0 = x0 + static_cast<int>(k) * width / static_cast<int>(n);
      const int sx1 = x0 + static_cast<int>(k + 1) * width / static_cast<int>(n) - 1;
      if (sx1 < sx0) continue;
      plan(routes_[order[k]], v.uavs[order[k]].cell, sx0, sx1, y0, y1, v.footprint.reach);
    }
  }

  void choose(const SearchView& v, std::span<Action> out) override {
    claims_.begin(v.grid);
    for (std::size_t i = 0; i < v.uavs.size(); ++i) {
      const UavState& u = v.uavs[i];
      auto& route = routes_[i];
      // A waypoint counts as reached within one cell; one not reached in 4 x its distance
      // plus 8 cycles is skipped, so no turn-limited orbit can stall the sweep.
      while (next_[i] < route.size() && chebyshev(u.cell, route[next_[i]]) <= 1) {
        ++next_[i];
        stuck_[i] = 0;
      }
      if (next_[i] < route.size() && ++stuck_[i] > 4 * chebyshev(u.cell, route[next_[i]]) + 8) {
        ++next_[i];
        stuck_[i] = 0;
      }
      if (next_[i] < route.size()) {
        out[i] = steer(v, i, route[next_[i]]);
        claims_.take_footprint(v, out[i] == kHover ? u.cell : step(u.cell, out[i]));
      } else {
        out[i] = greedy_decision(v, i, claims_);  // clean-up phase
      }
    }
  }

 protected:
  /// Waypoints covering strip [sx0, sx1] x [y0, y1] for a UAV starting at `start`.
  virtual void plan(std::vector<Cell>& route, Cell start, int sx0, int sx1, int y0, int y1,
                    int reach) = 0;

 private:
  std::vector<std::vector<Cell>> routes_;
  std::vector<std::size_t> next_;
  std::vector<int> stuck_;
  Claims claims_;
};

// Lane centres across [a0, a1] for a footprint of half-width `reach`: a0 + reach, then every
// 2 reach + 1, with a last lane at a1 - reach if the previous one leaves cells uncovered.
std::vector<int> lanes(int a0, int a1, int reach) {
  std::vector<int> out;
  const int w = 2 * reach + 1;
  int x = std::min(a0 + reach, a1);
  out.push_back(x);
  while (x + reach < a1) {
    x = std::min(x + w, a1 - reach);
    if (x <= out.back()) x = out.back() + 1;
    out.push_back(x);
  }
  return out;
}

// Boustrophedon: north-south lanes through the strip, the first from the end nearer the UAV.
class LawnmowerPolicy final : public WaypointPolicy {
 protected:
  void plan(std::vector<Cell>& route, Cell start, int sx0, int sx1, int y0, int y1,
            int reach) override {
    const int lo = std::min(y0 + reach, y1);
    const int hi = std::max(y1 - reach, lo);
    bool up = std::abs(start.y - lo) <= std::abs(start.y - hi);
    for (int x : lanes(sx0, sx1, reach)) {
      route.push_back(Cell{x, up ? lo : hi});
      route.push_back(Cell{x, up ? hi : lo});
      up = !up;
    }
  }
};

// Inward rectangular spiral through the strip: up the west side, along the north, down the
// east, back along the south, each ring 2 reach + 1 cells inside the last.
class SpiralPolicy final : public WaypointPolicy {
 protected:
  void plan(std::vector<Cell>& route, Cell /*start*/, int sx0, int sx1, int y0, int y1,
            int reach) override {
    const int w = 2 * reach + 1;
    int l = std::min(sx0 + reach, sx1), r = std::max(sx1 - reach, l);
    int b = std::min(y0 + reach, y1), t = std::max(y1 - reach, b);
    route.push_back(Cell{l, b});
    for (;;) {
      route.push_back(Cell{l, t});
      l += w;
      if (l > r) break;
      route.push_back(Cell{r, t});
      t -= w;
      if (b > t) break;
      route.push_back(Cell{r, b});
      r -= w;
      if (l > r) break;
      route.push_back(Cell{l, b});
      b += w;
      if (b > t) break;
    }
  }
};

// The unresolved cells of the GTPM whose p is a local maximum among the unresolved cells (no
// unresolved neighbour higher, none equal at a lower index), ascending index, written to
// `out`. Once a blob's centre resolves, the rest of the blob shows up as centres of its own.
void blob_centres(const SearchView& v, std::vector<int>& out) {
  out.clear();
  for (int idx : v.unresolved) {
    const Cell c = v.grid.cell(idx);
    const double q = v.gtpm.q[static_cast<std::size_t>(idx)];  // lower q: higher p
    bool peak = true;
    for (int dy = -1; dy <= 1 && peak; ++dy) {
      for (int dx = -1; dx <= 1 && peak; ++dx) {
        const Cell o{c.x + dx, c.y + dy};
        if ((dx == 0 && dy == 0) || !v.grid.contains(o)) continue;
        const int oi = v.grid.index(o);
        const double oq = v.gtpm.q[static_cast<std::size_t>(oi)];
        if (is_resolved(oq, v.model)) continue;  // a confirmed target leaves its rim a centre
        if (oq < q || (oq == q && oi < idx)) peak = false;
      }
    }
    if (peak) out.push_back(idx);
  }
}

// The receding-horizon team tour (MODEL §5.5): the blob centres of the fused map (its
// unresolved cells whose p is a local maximum among the unresolved) are the nodes of
// CompletionBounds::tour's model, each to be watched for the detections a target there would
// need; the exact minimum-makespan tour (ties: the least total) assigns them to UAVs in order,
// re-planned from where the UAVs are whenever the set of centres changes. A UAV decides as
// greedy does on the cells within the footprint's reach of its next centre only (its blob),
// steering for the centre when its next footprint would see none of them. A UAV with no centre left
// decides as greedy does, away from every planned centre; so does every UAV while the map has more
// centres than the planner takes.
//
// The oracle tour is the same policy with the true targets that are still unresolved as its
// nodes instead of the blob centres: what the tour would do if it knew the layout (a reference
// for how near the team-tour bound any policy can play with noisy readings, and a privileged
// teacher for one fixed layout). Once every target is resolved it decides as greedy does.
class TourPolicy final : public SearchPolicy {
 public:
  explicit TourPolicy(bool oracle = false) : oracle_{oracle} {}
  void begin_episode(const SearchView& /*view*/) override { planned_.clear(); }

  void choose(const SearchView& v, std::span<Action> out) override {
    find_centres(v);
    claims_.begin(v.grid);
    if (centres_.size() > static_cast<std::size_t>(TeamTourPlanner::kMaxNodes)) {
      for (std::size_t i = 0; i < v.uavs.size(); ++i) out[i] = greedy_decision(v, i, claims_);
      planned_.clear();
      return;
    }
    if (centres_ != planned_) replan(v);
    // Every planned centre is somebody's: a UAV that decides as greedy steers elsewhere.
    for (const std::vector<int>& route : routes_) {
      for (int idx : route) claims_.add_target(v.grid.cell(idx));
    }
    for (std::size_t i = 0; i < v.uavs.size(); ++i) {
      const std::vector<int>& route = routes_[i];
      if (route.empty()) {
        out[i] = greedy_decision(v, i, claims_);
        continue;
      }
      const Cell c = v.grid.cell(route.front());
      out[i] = greedy_decision(v, i, claims_, &c);
    }
  }

 private:
  void find_centres(const SearchView& v) {
    if (!oracle_) {
      blob_centres(v, centres_);
      return;
    }
    centres_.clear();
    for (const Cell t : v.truth) {
      const int idx = v.grid.index(t);
      if (!is_resolved(v.gtpm.q[static_cast<std::size_t>(idx)], v.model)) centres_.push_back(idx);
    }
  }

  void replan(const SearchView& v) {
    nodes_.clear();
    need_.clear();
    starts_.clear();
    for (int idx : centres_) {
      nodes_.push_back(v.grid.cell(idx));
      need_.push_back(
          std::max(1, looks_needed(v.gtpm.q[static_cast<std::size_t>(idx)], true, v.model)));
    }
    for (const UavState& u : v.uavs) starts_.push_back(u.cell);
    const TeamTour& tour = planner_.plan(nodes_, need_, starts_, v.footprint.reach);
    routes_.resize(v.uavs.size());
    for (std::size_t i = 0; i < v.uavs.size(); ++i) {
      routes_[i].clear();
      for (int j : tour.routes[i]) routes_[i].push_back(centres_[static_cast<std::size_t>(j)]);
    }
    planned_ = centres_;
  }

  bool oracle_;
  TeamTourPlanner planner_;
  std::vector<int> centres_, planned_;
  std::vector<Cell> nodes_, starts_;
  std::vector<int> need_;
  std::vector<std::vector<int>> routes_;  // per UAV, centre cell indices in visiting order
  Claims claims_;
};

// A 64-bit mix of (a, b): splitmix64's finaliser over a ^ golden-ratio-scaled b. The rollout's
// counter-based draws: one value per (sample, cycle, cell, UAV), the same for every candidate.
std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// Multiagent rollout of greedy (MODEL §5.5; Bertsekas, "Multiagent reinforcement learning:
// rollout and policy iteration", IEEE/CAA J. Autom. Sinica 8(2), 2021). The UAVs decide one
// after another: UAV i tries each allowed action, the UAVs before it keeping what they chose
// and the UAVs after it deciding as greedy does, and then every UAV plays greedy until the map
// is resolved. A candidate's score is the mean number of cycles to the end over `samples`
// simulations of the sensor: the targets stand at the centres of the episode's initial map
// (the default prior is centred on them), each reading is drawn from P_d or P_f, and every
// map update follows the mission's (sense, fuse, freeze). Every candidate sees the same
// reading draws (common random numbers, a hash of sample, cycle, cell and UAV), and greedy's
// own action is kept unless another one is better on average by more than `margin` cycles.
// The draws are seeded from the decision's state, so the policy is a deterministic function
// of what it sees.
class RolloutPolicy final : public SearchPolicy {
 public:
  explicit RolloutPolicy(const RolloutSettings& s)
      : samples_{s.samples}, horizon_{s.horizon}, margin_{s.margin} {}

  void begin_episode(const SearchView& v) override {
    blob_centres(v, peaks_);
    peak_.assign(static_cast<std::size_t>(v.grid.cells()), 0);
    for (int idx : peaks_) peak_[static_cast<std::size_t>(idx)] = 1;
  }

  void choose(const SearchView& v, std::span<Action> out) override {
    const std::size_t n = v.uavs.size();
    if (peak_.size() != static_cast<std::size_t>(v.grid.cells())) begin_episode(v);
    prepare(v);
    std::uint64_t seed = mix(0x726f6c6c6f7574ULL, v.cycle);
    for (int idx : v.unresolved) {
      seed = mix(seed, std::bit_cast<std::uint64_t>(v.gtpm.q[static_cast<std::size_t>(idx)]));
    }
    for (const UavState& u : v.uavs) {
      seed = mix(seed, static_cast<std::uint64_t>(v.grid.index(u.cell)) * 8 +
                           static_cast<std::uint64_t>(u.last_heading));
    }
    fixed_.clear();
    base_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      // Greedy's own choice for UAV i after the UAVs before it chose.
      claims_.begin(v.grid);
      replay_prefix(v, i);
      const Action base = greedy_decision(v, i, claims_);
      base_.push_back(base);
      Action best = base;
      double best_cost = mean_cost(v, i, base, seed);
      for (int d = 0; d < kActionCount; ++d) {
        const auto a = static_cast<Action>(d);
        if (a == base || !v.masks[i].allows(a)) continue;
        const double c = mean_cost(v, i, a, seed);
        if (c < best_cost - margin_) {
          best = a;
          best_cost = c;
        }
      }
      fixed_.push_back(best);
      out[i] = best;
    }
  }

 private:
  void claim(const SearchView& v, std::size_t j, Action a) {
    claims_.take_footprint(v, a == kHover ? v.uavs[j].cell : step(v.uavs[j].cell, a));
  }

  // The claims of the UAVs before i as they decided: a UAV that kept greedy's action claims
  // what greedy claims (its footprint and the cell it steers for), another its footprint.
  void replay_prefix(const SearchView& v, std::size_t i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (fixed_[j] == base_[j]) {
        greedy_decision(v, j, claims_);
      } else {
        claim(v, j, fixed_[j]);
      }
    }
  }

  // Sizes the scratch maps once per grid.
  void prepare(const SearchView& v) {
    const auto cells = static_cast<std::size_t>(v.grid.cells());
    if (sim_.q.size() != cells) {
      sim_.grid = v.grid;
      sim_.q.assign(cells, 0.0);
      u_.assign(cells, 0.0);
      target_.assign(cells, 0);
      inc_.assign(cells, 0.0);
      touched_.reserve(cells);
      unresolved_.reserve(cells);
    }
    uavs_.assign(v.uavs.begin(), v.uavs.end());
    masks_.assign(v.masks.begin(), v.masks.end());
    acts_.assign(v.uavs.size(), kHover);
  }

  double mean_cost(const SearchView& v, std::size_t i, Action first, std::uint64_t seed) {
    double total = 0.0;
    for (int m = 0; m < samples_; ++m) total += simulate(v, i, first, mix(seed, m));
    return total / samples_;
  }

  // Cycles until the simulated map is resolved (at most `horizon_`; unresolved cells left at
  // the horizon count one cycle each).
  double simulate(const SearchView& v, std::size_t i, Action first, std::uint64_t seed) {
    const std::size_t n = v.uavs.size();
    std::copy(v.gtpm.q.begin(), v.gtpm.q.end(), sim_.q.begin());
    std::copy(v.uncertainty.begin(), v.uncertainty.end(), u_.begin());
    unresolved_.assign(v.unresolved.begin(), v.unresolved.end());
    for (int idx : unresolved_) {
      const auto c = static_cast<std::size_t>(idx);
      target_[c] = peak_[c];
    }
    std::copy(v.uavs.begin(), v.uavs.end(), uavs_.begin());
    std::copy(v.masks.begin(), v.masks.end(), masks_.begin());
    for (int t = 0; t < horizon_; ++t) {
      const SearchView sv{v.grid, v.footprint, v.model, v.cycle + static_cast<std::uint64_t>(t),
                          uavs_,  masks_,      {},      sim_,
                          u_,     unresolved_, v.truth};
      claims_.begin(v.grid);
      std::size_t j0 = 0;
      if (t == 0) {
        replay_prefix(v, i);
        for (std::size_t j = 0; j < i; ++j) acts_[j] = fixed_[j];
        if (first == base_[i]) {
          greedy_decision(v, i, claims_);
        } else {
          claim(v, i, first);
        }
        acts_[i] = first;
        j0 = i + 1;
      }
      for (std::size_t j = j0; j < n; ++j) acts_[j] = greedy_decision(sv, j, claims_);
      // Move, then sense: each UAV reads every in-grid cell of its footprint that is still
      // unresolved; the increments of one cycle add up and are fused at once.
      const std::uint64_t cycle_seed = mix(seed, static_cast<std::uint64_t>(t) + 1000003ULL);
      for (std::size_t j = 0; j < n; ++j) {
        uavs_[j] = apply_action(uavs_[j], acts_[j]);
        for (Cell o : v.footprint.offsets) {
          const Cell c{uavs_[j].cell.x + o.x, uavs_[j].cell.y + o.y};
          if (!v.grid.contains(c)) continue;
          const auto idx = static_cast<std::size_t>(v.grid.index(c));
          if (is_resolved(sim_.q[idx], v.model)) continue;
          const double draw = unit(mix(cycle_seed, idx * 16 + j));
          const bool target = target_[idx] != 0;
          const std::uint8_t reading =
              v.model.noiseless ? target : draw < (target ? v.model.p_d : v.model.p_f);
          if (inc_[idx] == 0.0) touched_.push_back(static_cast<int>(idx));
          inc_[idx] += log_odds_increment(reading, v.model);
        }
      }
      bool resolved_any = false;
      for (int idx : touched_) {
        const auto c = static_cast<std::size_t>(idx);
        sim_.q[c] = clamp_log_odds(sim_.q[c] + inc_[c], v.model);
        inc_[c] = 0.0;
        u_[c] = uncertainty(sim_.q[c], v.model);
        resolved_any = resolved_any || is_resolved(sim_.q[c], v.model);
      }
      touched_.clear();
      if (resolved_any) {
        std::erase_if(unresolved_, [&](int c) {
          return is_resolved(sim_.q[static_cast<std::size_t>(c)], v.model);
        });
        if (unresolved_.empty()) return t + 1;
      }
      for (std::size_t j = 0; j < n; ++j) masks_[j] = action_mask(uavs_[j], v.grid);
    }
    return horizon_ + static_cast<double>(unresolved_.size());
  }

  int samples_;
  int horizon_;
  double margin_;
  Tpm sim_;
  std::vector<double> u_, inc_;
  std::vector<std::uint8_t> target_, peak_;
  std::vector<int> peaks_;
  std::vector<int> touched_, unresolved_;
  std::vector<UavState> uavs_;
  std::vector<ActionMask> masks_;
  std::vector<Action> acts_, fixed_, base_;
  Claims claims_;
};

constexpr std::array<std::string_view, 6> kNames = {"lawnmower", "spiral",  "greedy",
                                                    "tour",      "rollout", "oracle-tour"};

}  // namespace

void ExternalSearchPolicy::set_actions(std::span<const Action> actions) {
  actions_.assign(actions.begin(), actions.end());
  fresh_ = true;
}

void ExternalSearchPolicy::choose(const SearchView& view, std::span<Action> out) {
  if (!fresh_ || actions_.size() != view.uavs.size()) {
    throw std::logic_error("ExternalSearchPolicy: set_actions() with one action per UAV first");
  }
  std::copy(actions_.begin(), actions_.end(), out.begin());
  fresh_ = false;
}

std::unique_ptr<SearchPolicy> make_search_policy(std::string_view name,
                                                 const RolloutSettings& rollout) {
  if (name == "greedy") return std::make_unique<GreedyPolicy>();
  if (name == "lawnmower") return std::make_unique<LawnmowerPolicy>();
  if (name == "spiral") return std::make_unique<SpiralPolicy>();
  if (name == "tour") return std::make_unique<TourPolicy>();
  if (name == "rollout") return make_rollout_policy(rollout);
  if (name == "oracle-tour") return std::make_unique<TourPolicy>(/*oracle=*/true);
  throw InputError(
      "", "search.policy", std::string(name),
      "unknown search policy: expected lawnmower, spiral, greedy, tour, rollout or oracle-tour");
}

std::unique_ptr<SearchPolicy> make_rollout_policy(const RolloutSettings& settings) {
  if (settings.samples < 1 || settings.horizon < 1 || !(settings.margin >= 0.0)) {
    throw std::invalid_argument("make_rollout_policy: samples and horizon >= 1, margin >= 0");
  }
  return std::make_unique<RolloutPolicy>(settings);
}

std::span<const std::string_view> search_policy_names() { return kNames; }

}  // namespace cosearch::mission
