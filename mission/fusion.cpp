#include "mission/fusion.h"

namespace cosearch::mission {

PendingUpdates make_pending_updates(const Grid& grid) {
  const auto n = static_cast<std::size_t>(grid.cells());
  PendingUpdates u{std::vector<double>(n, 0.0), {}, std::vector<std::uint8_t>(n, 0)};
  u.touched.reserve(n);
  return u;
}

void add_increment(PendingUpdates& u, int cell, double dq) {
  const auto c = static_cast<std::size_t>(cell);
  if (u.is_touched[c] == 0) {
    u.is_touched[c] = 1;
    u.touched.push_back(cell);
  }
  u.dq[c] += dq;
}

void clear(PendingUpdates& u) {
  for (int cell : u.touched) {
    const auto c = static_cast<std::size_t>(cell);
    u.dq[c] = 0.0;
    u.is_touched[c] = 0;
  }
  u.touched.clear();
}

int sense(const UavState& uav, const TargetLayout& truth, const Footprint& footprint,
          const SensorConfig& sensor, const TpmModel& model, Tpm& ltpm, PendingUpdates& pending,
          des::Rng& rng, std::span<int> changed) {
  const Grid& g = ltpm.grid;
  int n = 0;
  for (Cell o : footprint.offsets) {
    const Cell c{uav.cell.x + o.x, uav.cell.y + o.y};
    if (!g.contains(c)) continue;
    const int idx = g.index(c);
    const auto i = static_cast<std::size_t>(idx);
    const std::uint8_t a = draw_reading(truth.is_target[i] != 0, sensor, rng);
    double& q = ltpm.q[i];
    if (model.freeze_resolved && is_resolved(q, model)) continue;
    // MODEL §3 log-odds form: dQ = ln(P_f/P_d) on a = 1, ln((1-P_f)/(1-P_d)) on a = 0.
    const double dq = log_odds_increment(a, model);
    q = clamp_log_odds(q + dq, model);
    add_increment(pending, idx, dq);
    changed[static_cast<std::size_t>(n++)] = idx;
  }
  return n;
}

FusionWork make_fusion_work(const Grid& grid) {
  const auto n = static_cast<std::size_t>(grid.cells());
  FusionWork w{std::vector<double>(n, 0.0), std::vector<std::uint64_t>(n, 0), 0, {}, {}};
  w.cells.reserve(n);
  w.old_q.reserve(n);
  return w;
}

void fuse_updates(Tpm& gtpm, std::span<PendingUpdates> pending, std::span<const std::uint8_t> mu,
                  const TpmModel& model, bool retain_unsent, FusionWork& work) {
  ++work.epoch;
  work.cells.clear();
  work.old_q.clear();
  // Sum first, apply once: the freeze test uses GTPM(t), and the order of UAVs cannot matter
  // beyond floating-point summation order (which is fixed: UAV index order).
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (mu[i] == 0) continue;
    for (int cell : pending[i].touched) {
      const auto c = static_cast<std::size_t>(cell);
      if (work.mark[c] != work.epoch) {
        work.mark[c] = work.epoch;
        work.sum[c] = 0.0;
        work.cells.push_back(cell);
        work.old_q.push_back(gtpm.q[c]);
      }
      work.sum[c] += pending[i].dq[c];
    }
  }
  for (int cell : work.cells) {
    const auto c = static_cast<std::size_t>(cell);
    double& q = gtpm.q[c];
    if (model.freeze_resolved && is_resolved(q, model)) continue;
    q = clamp_log_odds(q + work.sum[c], model);  // MODEL §3: GTPM(t+1) = GTPM(t) + sum mu_i dQ_i
  }
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (mu[i] != 0 || !retain_unsent) clear(pending[i]);
  }
}

void broadcast(const Tpm& gtpm, std::span<Tpm> ltpms, std::span<const int> cells) {
  for (Tpm& l : ltpms) {
    for (int cell : cells) {
      const auto c = static_cast<std::size_t>(cell);
      l.q[c] = gtpm.q[c];
    }
  }
}

}  // namespace cosearch::mission
