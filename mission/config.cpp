#include "mission/config.h"

#include <cmath>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "mission/grid.h"

namespace cosearch::mission {
namespace {

struct Problems {
  ConfigProblems list;
  template <class V>
  void add(const char* key, const V& value, std::string what) {
    list.push_back(ConfigProblem{key, fmt::format("{}", value), std::move(what)});
  }
};

bool whole_multiple(double total, double part) {
  const double n = total / part;
  return n >= 1.0 - 1e-9 && std::fabs(n - std::round(n)) <= 1e-9 * std::max(1.0, n);
}

// One check per section, each adding its problems in key order. The grid, when the area makes
// one, bounds the UAV start cells and the number of targets.
std::optional<Grid> validate_area(const AreaConfig& a, Problems& p) {
  bool grid_ok = true;
  if (!(a.cell_m > 0.0)) {
    p.add("area.cell_m", a.cell_m, "must be > 0");
    grid_ok = false;
  }
  if (!(a.width_m > 0.0)) {
    p.add("area.width_m", a.width_m, "must be > 0");
    grid_ok = false;
  } else if (grid_ok && !whole_multiple(a.width_m, a.cell_m)) {
    p.add("area.width_m", a.width_m, "must be a whole multiple (>= 1) of area.cell_m");
    grid_ok = false;
  }
  if (!(a.height_m > 0.0)) {
    p.add("area.height_m", a.height_m, "must be > 0");
    grid_ok = false;
  } else if (grid_ok && !whole_multiple(a.height_m, a.cell_m)) {
    p.add("area.height_m", a.height_m, "must be a whole multiple (>= 1) of area.cell_m");
    grid_ok = false;
  }
  // Grids beyond 4096 cells a side would overflow the int cell indices (and no map that size
  // fits in memory several times over, as LTPMs, GTPM and the learner's inputs need).
  constexpr double kMaxCellsPerSide = 4096;
  if (grid_ok && a.width_m / a.cell_m > kMaxCellsPerSide + 0.5) {
    p.add("area.width_m", a.width_m, "gives more than 4096 cells along x (area.width_m / area.cell_m)");
    grid_ok = false;
  }
  if (grid_ok && a.height_m / a.cell_m > kMaxCellsPerSide + 0.5) {
    p.add("area.height_m", a.height_m, "gives more than 4096 cells along y (area.height_m / area.cell_m)");
    grid_ok = false;
  }
  if (!grid_ok) return std::nullopt;
  return make_grid(a);
}

void validate_uav(const MissionConfig& cfg, const std::optional<Grid>& grid, Problems& p) {
  const UavConfig& u = cfg.uav;
  const AreaConfig& a = cfg.area;
  if (u.count < 1) p.add("uav.count", u.count, "must be >= 1");
  if (grid && u.count > grid->cells()) {
    p.add("uav.count", u.count,
          fmt::format("more UAVs than the {} cells of the grid", grid->cells()));
  }
  if (!(u.altitude_m > 0.0)) p.add("uav.altitude_m", u.altitude_m, "must be > 0");
  if (!(u.speed_mps > 0.0)) {
    p.add("uav.speed_mps", u.speed_mps, "must be > 0");
  } else if (u.speed_mps * cfg.timing.cycle_s < a.cell_m * (1.0 - 1e-9)) {
    p.add("uav.speed_mps", u.speed_mps,
          "too slow to fly one cell (area.cell_m) per search cycle (timing.cycle_s)");
  }
  if (u.start_heading < 0 || u.start_heading > 7) {
    p.add("uav.start_heading", u.start_heading, "must be in 0..7 (counter-clockwise from east)");
  }
  if (!u.start_cells.empty()) {
    if (static_cast<int>(u.start_cells.size()) != u.count) {
      p.add("uav.start_cells", u.start_cells.size(), "must list exactly uav.count cells");
    }
    for (Cell c : u.start_cells) {
      if (grid && !grid->contains(c)) {
        p.add("uav.start_cells", fmt::format("({},{})", c.x, c.y), "cell outside the grid");
      }
    }
  }
}

void validate_sensor(const SensorConfig& s, Problems& p) {
  if (!(s.radius_m >= 0.0)) p.add("sensor.radius_m", s.radius_m, "must be >= 0");
  if (!(s.p_d > 0.0 && s.p_d < 1.0)) p.add("sensor.p_d", s.p_d, "must be in (0, 1)");
  if (!(s.p_f > 0.0 && s.p_f < 1.0)) p.add("sensor.p_f", s.p_f, "must be in (0, 1)");
  if (s.p_d > 0.0 && s.p_d < 1.0 && s.p_f > 0.0 && s.p_f < 1.0 && !(s.p_d > s.p_f)) {
    p.add("sensor.p_d", s.p_d, "must exceed sensor.p_f, or a detection carries no evidence");
  }
}

void validate_tpm(const TpmConfig& t, const std::optional<Grid>& grid, Problems& p) {
  if (!(t.eta_0 > 0.0 && t.eta_0 < 0.5)) p.add("tpm.eta_0", t.eta_0, "must be in (0, 0.5)");
  if (!(t.eta_1 > 0.5 && t.eta_1 < 1.0)) p.add("tpm.eta_1", t.eta_1, "must be in (0.5, 1)");
  if (t.eta_0 > 0.0 && t.eta_0 < 0.5 && t.eta_1 > 0.5 && t.eta_1 < 1.0) {
    const double needed = std::max(std::log(1.0 / t.eta_0 - 1.0), -std::log(1.0 / t.eta_1 - 1.0));
    if (!(t.q_clamp > needed)) {
      p.add("tpm.q_clamp", t.q_clamp,
            fmt::format("must exceed the thresholds' |Q| = {:.4g}, or no cell resolves", needed));
    }
  } else if (!(t.q_clamp > 0.0)) {
    p.add("tpm.q_clamp", t.q_clamp, "must be > 0");
  }
  if (!(t.k_q > 0.0)) p.add("tpm.k_q", t.k_q, "must be > 0");
  if (!(t.sigma_0_cells > 0.0)) p.add("tpm.sigma_0_cells", t.sigma_0_cells, "must be > 0");
  if (!(t.sigma_1_cells > 0.0)) p.add("tpm.sigma_1_cells", t.sigma_1_cells, "must be > 0");
  if (!(t.prior_error_sigma >= 0.0)) {
    p.add("tpm.prior_error_sigma", t.prior_error_sigma, "must be >= 0");
  }
  if (t.min_target_separation < 1) {
    p.add("tpm.min_target_separation", t.min_target_separation,
          "must be >= 1 (at most one target per cell)");
  }
  if (t.targets < 0) {
    p.add("tpm.targets", t.targets, "must be >= 0");
  } else if (grid && t.min_target_separation >= 1) {
    const int border = t.targets_on_border ? 0 : 1;
    const int w = std::max(0, grid->nx - 2 * border);
    const int h = std::max(0, grid->ny - 2 * border);
    const int sep = t.min_target_separation;
    // The densest packing at Chebyshev separation sep is the square lattice of pitch sep.
    const long fit = static_cast<long>((w + sep - 1) / sep) * ((h + sep - 1) / sep);
    if (t.targets > fit) {
      p.add(
          "tpm.targets", t.targets,
          fmt::format("more targets than fit: at most {} on the {} x {} {} cells at separation {}",
                      fit, w, h, t.targets_on_border ? "" : "interior", sep));
    }
  }
}

void validate_timing(const TimingConfig& tm, double upload_window_s, Problems& p) {
  if (!(tm.cycle_s > 0.0)) p.add("timing.cycle_s", tm.cycle_s, "must be > 0");
  if (!(tm.sense_offset_s >= 0.0))
    p.add("timing.sense_offset_s", tm.sense_offset_s, "must be >= 0");
  if (!(tm.upload_offset_s > tm.sense_offset_s)) {
    p.add("timing.upload_offset_s", tm.upload_offset_s, "must come after timing.sense_offset_s");
  }
  if (!(tm.fuse_offset_s >= tm.upload_offset_s + upload_window_s)) {
    p.add("timing.fuse_offset_s", tm.fuse_offset_s,
          fmt::format("must leave the upload window ({} s from timing.upload_offset_s = {} s) "
                      "time to end",
                      upload_window_s, tm.upload_offset_s));
  }
  if (!(tm.broadcast_offset_s > tm.fuse_offset_s)) {
    p.add("timing.broadcast_offset_s", tm.broadcast_offset_s,
          "must come after timing.fuse_offset_s");
  }
  if (!(tm.decide_offset_s > tm.broadcast_offset_s)) {
    p.add("timing.decide_offset_s", tm.decide_offset_s,
          "must come after timing.broadcast_offset_s");
  }
  if (!(tm.decide_offset_s < tm.cycle_s)) {
    p.add("timing.decide_offset_s", tm.decide_offset_s, "must come before timing.cycle_s");
  }
}

}  // namespace

ConfigProblems validate(const MissionConfig& cfg, double upload_window_s) {
  Problems p;
  const std::optional<Grid> grid = validate_area(cfg.area, p);
  validate_uav(cfg, grid, p);
  validate_sensor(cfg.sensor, p);
  validate_tpm(cfg.tpm, grid, p);
  validate_timing(cfg.timing, upload_window_s, p);
  if (cfg.max_cycles < 1) p.add("run.max_cycles", cfg.max_cycles, "must be >= 1");
  if (cfg.rollout.samples < 1 || cfg.rollout.samples > 100000) {
    p.add("run.rollout_samples", cfg.rollout.samples, "must be in [1, 100000]");
  }
  if (!(cfg.rollout.margin >= 0.0)) p.add("run.rollout_margin", cfg.rollout.margin, "must be >= 0");
  return p.list;
}

void check(const MissionConfig& cfg, double upload_window_s) {
  const ConfigProblems problems = validate(cfg, upload_window_s);
  if (!problems.empty()) {
    throw InputError("", problems.front().key, problems.front().value, problems.front().what);
  }
}

}  // namespace cosearch::mission
