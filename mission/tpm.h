#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "des/random.h"
#include "mission/config.h"
#include "mission/grid.h"

namespace cosearch::mission {

/// The log-odds constants that follow from the config (MODEL §3, log-odds form).
struct TpmModel {
  double p_d = 0.9;        ///< P_d, detection probability (for policies that simulate readings)
  double p_f = 0.1;        ///< P_f, false-alarm probability
  bool noiseless = false;  ///< every reading is the truth (`sensor.noiseless`)
  double hit_step = 0.0;   ///< ln(P_f / P_d): added on a = 1 (-2.197 at the defaults)
  double miss_step = 0.0;  ///< ln((1 - P_f) / (1 - P_d)): added on a = 0 (+2.197)
  double q_present = 0.0;  ///< ln(1/eta_1 - 1): resolved present when Q <= it (-2.944)
  double q_absent = 0.0;   ///< ln(1/eta_0 - 1): resolved absent when Q >= it (+2.944)
  double q_clamp = 20.0;   ///< |Q| <= q_clamp
  double k_q = 1.0;        ///< uncertainty exp(-k_q |Q|)
  bool freeze_resolved = true;
  /// Resolved tests compare in Q with this tolerance: filler cells sit exactly at eta_0.
  static constexpr double kTolerance = 1e-9;
};

/// The model constants of `cfg`.
TpmModel make_tpm_model(const SensorConfig& sensor, const TpmConfig& tpm);

/// Q = ln(1/p - 1), computed as log1p(-p) - log(p). p in (0, 1).
inline double log_odds_from_probability(double p) { return std::log1p(-p) - std::log(p); }
/// p = 1 / (1 + e^Q).
inline double probability_from_log_odds(double q) { return 1.0 / (1.0 + std::exp(q)); }

/// Bayes' update of one reading in probability form (MODEL §3, TPM), for reference and tests:
/// a = 1: p' = P_d p / (P_d p + P_f (1-p)); a = 0: p' = (1-P_d) p / ((1-P_d) p + (1-P_f)(1-p)).
double bayes_update_probability(double p, std::uint8_t reading, double p_d, double p_f);

/// The log-odds increment of one reading: hit_step on a = 1, miss_step on a = 0.
inline double log_odds_increment(std::uint8_t reading, const TpmModel& m) {
  return reading != 0 ? m.hit_step : m.miss_step;
}
/// Q clamped to [-q_clamp, q_clamp].
inline double clamp_log_odds(double q, const TpmModel& m) {
  return q < -m.q_clamp ? -m.q_clamp : (q > m.q_clamp ? m.q_clamp : q);
}
/// Q' = clamp(Q + increment(a)) (MODEL §3, log-odds form). Ignores freezing.
inline double log_odds_update(double q, std::uint8_t reading, const TpmModel& m) {
  return clamp_log_odds(q + log_odds_increment(reading, m), m);
}

/// Resolved present: p >= eta_1, i.e. Q <= q_present (+ tolerance).
inline bool resolved_present(double q, const TpmModel& m) {
  return q <= m.q_present + TpmModel::kTolerance;
}
/// Resolved absent: p <= eta_0, i.e. Q >= q_absent (- tolerance).
inline bool resolved_absent(double q, const TpmModel& m) {
  return q >= m.q_absent - TpmModel::kTolerance;
}
/// A cell is resolved ("searched") when either threshold is reached.
inline bool is_resolved(double q, const TpmModel& m) {
  return resolved_present(q, m) || resolved_absent(q, m);
}
/// u = exp(-k_q |Q|): 1 at p = 0.5 (MODEL §3, uncertainty).
inline double uncertainty(double q, const TpmModel& m) { return std::exp(-m.k_q * std::fabs(q)); }

/// A target probability map in log-odds, one Q per cell (index y * N_x + x).
struct Tpm {
  Grid grid;
  std::vector<double> q;
};

/// Resolved cells of `tpm`.
int resolved_cells(const Tpm& tpm, const TpmModel& m);
/// Coverage eta_c = resolved cells / (N_x N_y) (paper Eq. 19).
double coverage(const Tpm& tpm, const TpmModel& m);
/// Sum of u over every cell.
double total_uncertainty(const Tpm& tpm, const TpmModel& m);

/// Ground truth of one episode: the target cells, and a per-cell flag.
struct TargetLayout {
  Grid grid;
  std::vector<Cell> targets;
  std::vector<std::uint8_t> is_target;  ///< per cell index
};

/// A layout from explicit target cells (for tests and scenario files).
TargetLayout make_layout(const Grid& grid, std::span<const Cell> targets);

/// Draws `tpm.targets` targets uniformly among the allowed cells (interior cells unless
/// `targets_on_border`), each redrawn until its Chebyshev distance to every target already
/// placed is at least `min_target_separation` (MODEL §3, initial TPM). When the draws jam (no
/// admissible cell left) the layout restarts; throws std::runtime_error after 1000 restarts.
TargetLayout draw_layout(const Grid& grid, const TpmConfig& tpm, des::Rng& rng);

/// The prior centres c_m: the true target cells, offset per axis by N(0, prior_error_sigma)
/// when that is positive (MODEL §3).
std::vector<std::array<double, 2>> prior_centres(const TargetLayout& layout, const TpmConfig& tpm,
                                                 des::Rng& rng);

/// The initial map of paper Eq. 47: p0 = 1 - prod_m (1 - exp(-(dx^2/2s0^2 + dy^2/2s1^2)) /
/// (2 pi s0 s1)), every cell below eta_0 set to eta_0; returned in log-odds.
Tpm initial_tpm(const Grid& grid, std::span<const std::array<double, 2>> centres,
                const TpmConfig& tpm);

/// Targets whose cell is resolved present in `tpm` (found), and resolved absent (wrongly
/// cleared); non-target cells resolved present (false alarms).
struct TargetTally {
  int found = 0;
  int wrongly_cleared = 0;
  int false_alarms = 0;
};
TargetTally tally_targets(const Tpm& tpm, const TargetLayout& layout, const TpmModel& m);

/// The pinwheel of MODEL §3: four targets at offsets (2,1), (-1,2), (-2,-1), (1,-2) of one cell
/// lift that cell just above eta_0. Returns the number of such pinwheel centres in `layout`.
int count_pinwheels(const TargetLayout& layout);

}  // namespace cosearch::mission
