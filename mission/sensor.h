#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "des/random.h"
#include "mission/config.h"
#include "mission/grid.h"

namespace cosearch::mission {

/// The cells a UAV observes, as offsets from its own cell (MODEL §3, Sensor): every offset
/// (dx, dy) with L sqrt(dx^2 + dy^2) <= r_c. 3 x 3 at r_c = 300 m, L = 200 m.
struct Footprint {
  std::vector<Cell> offsets;  ///< row-major from (-reach, -reach)
  int reach = 0;              ///< largest |dx| (and |dy|) of any offset, cells
};

/// The footprint of a sensor of horizontal radius `radius_m` over cells of side `cell_m`.
/// A centre exactly on the circle counts as inside (relative tolerance 1e-9).
Footprint make_footprint(double radius_m, double cell_m);

/// The in-grid cells a UAV at `at` observes, as cell indices written to `out` (which must
/// hold footprint.offsets.size() entries), in footprint order. Returns how many were written.
int observed_cells(Cell at, const Footprint& footprint, const Grid& grid, std::span<int> out);

/// One reading of a cell: 1 with probability p_d over a target, p_f over an empty cell; with
/// `sensor.noiseless`, the truth. The draw is made either way, so the stream advances alike.
inline std::uint8_t draw_reading(bool target, const SensorConfig& sensor, des::Rng& rng) {
  const bool drawn = rng.bernoulli(target ? sensor.p_d : sensor.p_f);
  return (sensor.noiseless ? target : drawn) ? 1 : 0;
}

}  // namespace cosearch::mission
