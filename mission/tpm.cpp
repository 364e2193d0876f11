#include "mission/tpm.h"

#include <numbers>
#include <stdexcept>

namespace cosearch::mission {

TpmModel make_tpm_model(const SensorConfig& sensor, const TpmConfig& tpm) {
  TpmModel m;
  // MODEL §3, log-odds form: Q' = Q + ln(P_f/P_d) on a = 1, Q + ln((1-P_f)/(1-P_d)) on a = 0.
  m.p_d = sensor.p_d;
  m.p_f = sensor.p_f;
  m.noiseless = sensor.noiseless;
  m.hit_step = std::log(sensor.p_f / sensor.p_d);
  m.miss_step = std::log((1.0 - sensor.p_f) / (1.0 - sensor.p_d));
  m.q_present = log_odds_from_probability(tpm.eta_1);
  m.q_absent = log_odds_from_probability(tpm.eta_0);
  m.q_clamp = tpm.q_clamp;
  m.k_q = tpm.k_q;
  m.freeze_resolved = tpm.freeze_resolved;
  return m;
}

double bayes_update_probability(double p, std::uint8_t reading, double p_d, double p_f) {
  if (reading != 0) return p_d * p / (p_d * p + p_f * (1.0 - p));
  return (1.0 - p_d) * p / ((1.0 - p_d) * p + (1.0 - p_f) * (1.0 - p));
}

int resolved_cells(const Tpm& tpm, const TpmModel& m) {
  int n = 0;
  for (double q : tpm.q) n += is_resolved(q, m) ? 1 : 0;
  return n;
}

double coverage(const Tpm& tpm, const TpmModel& m) {
  return tpm.q.empty()
             ? 0.0
             : static_cast<double>(resolved_cells(tpm, m)) / static_cast<double>(tpm.q.size());
}

double total_uncertainty(const Tpm& tpm, const TpmModel& m) {
  double s = 0.0;
  for (double q : tpm.q) s += uncertainty(q, m);
  return s;
}

TargetLayout make_layout(const Grid& grid, std::span<const Cell> targets) {
  TargetLayout layout{grid,
                      {targets.begin(), targets.end()},
                      std::vector<std::uint8_t>(static_cast<std::size_t>(grid.cells()), 0)};
  for (Cell c : targets) layout.is_target[static_cast<std::size_t>(grid.index(c))] = 1;
  return layout;
}

TargetLayout draw_layout(const Grid& grid, const TpmConfig& tpm, des::Rng& rng) {
  const int border = tpm.targets_on_border ? 0 : 1;
  const int w = grid.nx - 2 * border;
  const int h = grid.ny - 2 * border;
  std::vector<Cell> placed;
  placed.reserve(static_cast<std::size_t>(tpm.targets));
  if (tpm.targets > 0 && (w <= 0 || h <= 0)) {
    throw std::runtime_error("mission: no cell may hold a target");
  }
  const auto candidates = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  auto admissible = [&](Cell c) {
    for (Cell p : placed) {
      if (chebyshev(c, p) < tpm.min_target_separation) return false;
    }
    return true;
  };
  for (int restart = 0; restart < 1000; ++restart) {
    placed.clear();
    bool jammed = false;
    while (static_cast<int>(placed.size()) < tpm.targets && !jammed) {
      // Rejection sampling as MODEL §3 words it; after many misses, check for a jam.
      bool ok = false;
      for (int attempt = 0; attempt < 4096 && !ok; ++attempt) {
        const auto k = static_cast<int>(rng.uniform_int(candidates));
        const Cell c{border + k % w, border + k / w};
        if (admissible(c)) {
          placed.push_back(c);
          ok = true;
        }
      }
      if (!ok) jammed = true;
    }
    if (!jammed) return make_layout(grid, placed);
  }
  throw std::runtime_error("mission: could not place the targets with their minimum separation");
}

std::vector<std::array<double, 2>> prior_centres(const TargetLayout& layout, const TpmConfig& tpm,
                                                 des::Rng& rng) {
  std::vector<std::array<double, 2>> out;
  out.reserve(layout.targets.size());
  for (Cell c : layout.targets) {
    std::array<double, 2> centre{static_cast<double>(c.x), static_cast<double>(c.y)};
    if (tpm.prior_error_sigma > 0.0) {
      centre[0] += rng.normal(0.0, tpm.prior_error_sigma);
      centre[1] += rng.normal(0.0, tpm.prior_error_sigma);
    }
    out.push_back(centre);
  }
  return out;
}

Tpm initial_tpm(const Grid& grid, std::span<const std::array<double, 2>> centres,
                const TpmConfig& tpm) {
  Tpm map{grid, std::vector<double>(static_cast<std::size_t>(grid.cells()))};
  const double s0 = tpm.sigma_0_cells;
  const double s1 = tpm.sigma_1_cells;
  const double norm = 1.0 / (2.0 * std::numbers::pi * s0 * s1);
  const double filler = log_odds_from_probability(tpm.eta_0);
  // The Gaussian is separable: exp(-(dx^2/2s0^2 + dy^2/2s1^2)) = gx(x) gy(y), so each centre
  // costs N_x + N_y exponentials instead of N_x N_y.
  const auto nx = static_cast<std::size_t>(grid.nx);
  const auto ny = static_cast<std::size_t>(grid.ny);
  std::vector<double> gx(centres.size() * nx), gy(centres.size() * ny);
  for (std::size_t m = 0; m < centres.size(); ++m) {
    for (std::size_t x = 0; x < nx; ++x) {
      const double dx = static_cast<double>(x) - centres[m][0];
      gx[m * nx + x] = std::exp(-dx * dx / (2.0 * s0 * s0));
    }
    for (std::size_t y = 0; y < ny; ++y) {
      const double dy = static_cast<double>(y) - centres[m][1];
      gy[m * ny + y] = norm * std::exp(-dy * dy / (2.0 * s1 * s1));
    }
  }
  for (std::size_t y = 0; y < ny; ++y) {
    for (std::size_t x = 0; x < nx; ++x) {
      // paper Eq. 47: p0 = 1 - prod_m (1 - exp(-(dx^2/(2 s0^2) + dy^2/(2 s1^2))) / (2 pi s0 s1)).
      double none = 1.0;
      for (std::size_t m = 0; m < centres.size(); ++m)
        none *= 1.0 - gx[m * nx + x] * gy[m * ny + y];
      const double p = 1.0 - none;
      map.q[y * nx + x] = p < tpm.eta_0 ? filler : log_odds_from_probability(p);
    }
  }
  return map;
}

TargetTally tally_targets(const Tpm& tpm, const TargetLayout& layout, const TpmModel& m) {
  TargetTally t;
  for (std::size_t i = 0; i < tpm.q.size(); ++i) {
    const double q = tpm.q[i];
    if (layout.is_target[i] != 0) {
      t.found += resolved_present(q, m) ? 1 : 0;
      t.wrongly_cleared += resolved_absent(q, m) ? 1 : 0;
    } else {
      t.false_alarms += resolved_present(q, m) ? 1 : 0;
    }
  }
  return t;
}

int count_pinwheels(const TargetLayout& layout) {
  static constexpr std::array<std::array<Cell, 4>, 2> kWheels = {{
      {{{2, 1}, {-1, 2}, {-2, -1}, {1, -2}}},  // MODEL §3
      {{{1, 2}, {-2, 1}, {-1, -2}, {2, -1}}},  // its mirror image
  }};
  const Grid& g = layout.grid;
  int n = 0;
  for (int y = 0; y < g.ny; ++y) {
    for (int x = 0; x < g.nx; ++x) {
      for (const auto& wheel : kWheels) {
        bool all = true;
        for (Cell o : wheel) {
          const Cell c{x + o.x, y + o.y};
          all = all && g.contains(c) && layout.is_target[static_cast<std::size_t>(g.index(c))];
        }
        n += all ? 1 : 0;
      }
    }
  }
  return n;
}

}  // namespace cosearch::mission
