#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "des/error.h"

namespace cosearch::mission {

/// A grid cell (x, y), 0 <= x < N_x, 0 <= y < N_y, identified by its centre (MODEL §3).
struct Cell {
  int x = 0;
  int y = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

/// [area]: the rectangular task area and its grid. N_x = width_m / cell_m (a whole number).
/// The scenario shorthand `area.size_m` sets width and height together.
struct AreaConfig {
  double width_m = 5000.0;
  double height_m = 5000.0;
  double cell_m = 200.0;  ///< L: cell side = distance flown in one search cycle
};

/// [uav]: the team. Start cells default to (0,0), (12,0), (24,0) on the 25 x 25 grid: in
/// general `count` cells spread evenly along the south edge (see default_start_cells).
struct UavConfig {
  int count = 3;
  double altitude_m = 100.0;
  double speed_mps = 20.0;
  std::vector<Cell> start_cells = {};  ///< empty: default_start_cells(count, grid)
  int start_heading = 2;               ///< 0..7 counter-clockwise from east; 2 = north
};

/// [sensor]: the downward sensor (MODEL §3, Sensor).
struct SensorConfig {
  double radius_m = 300.0;  ///< r_c, horizontal; every cell whose centre lies within it is seen
  double p_d = 0.9;         ///< detection probability, in (p_f, 1)
  double p_f = 0.1;         ///< false-alarm probability, in (0, p_d)
  /// What-if, off by default: every reading is the truth (1 exactly over a target), while the
  /// maps still update with the increments of p_d and p_f (MODEL §3, Sensor).
  bool noiseless = false;
};

/// [tpm]: the target probability maps, their prior and the fusion options (MODEL §3, TPM).
struct TpmConfig {
  double eta_0 = 0.05;                 ///< absence threshold: resolved when p <= eta_0
  double eta_1 = 0.95;                 ///< presence threshold: resolved when p >= eta_1
  double q_clamp = 20.0;               ///< |Q| bound of the log-odds maps
  double k_q = 1.0;                    ///< uncertainty u = exp(-k_q |Q|)
  double sigma_0_cells = 1.0;          ///< prior spread along x, cells (paper Eq. 47)
  double sigma_1_cells = 1.0;          ///< prior spread along y, cells
  int targets = 15;                    ///< stationary targets, at most one per cell
  int min_target_separation = 3;       ///< Chebyshev distance between targets, cells
  bool targets_on_border = false;      ///< false: targets only on interior cells
  double prior_error_sigma = 0.0;      ///< Gaussian offset of the prior centres, cells
  bool freeze_resolved = true;         ///< resolved cells take no further updates
  bool retain_unsent_updates = false;  ///< a failed upload's increments wait for the next one
  /// Unset: a new target layout every episode, from the episode's seed (MODEL §5). Set: every
  /// episode searches the one layout drawn from this seed (the paper trains its search
  /// policies from "the same initial environment"); sensor readings still vary per episode.
  std::optional<std::uint64_t> layout_seed{};
};

/// [timing]: the search cycle T_S and the stage offsets inside it (MODEL §2). Each stage runs
/// at cycle start + its offset; they must be ordered sense < upload <= fuse < broadcast <
/// decide < cycle_s, and the upload window (N_c slots, given by the assembly to validate)
/// must end by the fuse.
struct TimingConfig {
  double cycle_s = 10.0;
  double sense_offset_s = 0.0;      ///< T1
  double upload_offset_s = 0.5;     ///< T2 starts; the radio's N_c slots follow
  double fuse_offset_s = 2.0;       ///< T3
  double broadcast_offset_s = 2.5;  ///< T4
  double decide_offset_s = 3.0;     ///< heading decision and the move of one cell
};

/// The `rollout` search policy's parameters (MODEL §5.5; keys run.rollout_*).
struct RolloutSettings {
  int samples = 64;     ///< simulations of the readings per candidate action
  int horizon = 200;    ///< cycles simulated at most; cells left then count a cycle each
  double margin = 0.5;  ///< cycles another action must save on average to replace greedy's
};

/// Everything the mission layer needs. `max_cycles` is the assembly's [run] cycle limit.
struct MissionConfig {
  AreaConfig area;
  UavConfig uav;
  SensorConfig sensor;
  TpmConfig tpm;
  TimingConfig timing;
  int max_cycles = 500;
  RolloutSettings rollout;
};

/// Every problem of `cfg`, each naming its scenario key ("sensor.p_d"), value and the allowed
/// range. `upload_window_s` is the length of the radio's upload window (N_c x slot), which
/// must fit between the upload and fuse offsets; 0 when the assembly has no radio.
ConfigProblems validate(const MissionConfig& cfg, double upload_window_s = 0.0);

/// Throws InputError for the first problem of validate(cfg, upload_window_s), if any.
void check(const MissionConfig& cfg, double upload_window_s = 0.0);

}  // namespace cosearch::mission
