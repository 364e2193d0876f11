#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <vector>

#include "mission/config.h"

namespace cosearch::mission {

/// The N_x x N_y grid of cells; cell (x, y) has index y * N_x + x.
struct Grid {
  int nx = 0;
  int ny = 0;

  int cells() const { return nx * ny; }
  bool contains(Cell c) const { return c.x >= 0 && c.y >= 0 && c.x < nx && c.y < ny; }
  int index(Cell c) const { return c.y * nx + c.x; }
  Cell cell(int index) const { return Cell{index % nx, index / nx}; }
};

/// The centre of cell `c` in metres, the area's south-west corner at the origin:
/// ((x + 0.5) L, (y + 0.5) L). For the radio assembly's distances (the GCS stands at the
/// area centre, MODEL §1).
inline std::array<double, 2> cell_centre_m(Cell c, double cell_m) {
  return {(c.x + 0.5) * cell_m, (c.y + 0.5) * cell_m};
}

/// The grid of an area: N_x = round(width_m / cell_m), N_y = round(height_m / cell_m).
Grid make_grid(const AreaConfig& area);

/// An action index: 0..7 are the headings counter-clockwise from east, 8 is hover (MODEL §3).
using Action = std::uint8_t;
inline constexpr int kHeadingCount = 8;
inline constexpr int kActionCount = 9;
inline constexpr Action kHover = 8;

/// Unit steps Z[d] of the eight headings (MODEL §3): E, NE, N, NW, W, SW, S, SE.
inline constexpr std::array<Cell, kHeadingCount> kHeadingSteps = {
    {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}}};

/// Where heading `d` (0..7) leads from `c`: z(t+1) = z(t) + Z[d].
inline Cell step(Cell c, int d) {
  return Cell{c.x + kHeadingSteps[static_cast<std::size_t>(d)].x,
              c.y + kHeadingSteps[static_cast<std::size_t>(d)].y};
}

/// One UAV's kinematic state.
struct UavState {
  Cell cell;
  int last_heading = 2;       ///< 0..7, the heading flown last (at the start: uav.start_heading)
  bool hovered = false;       ///< the last action was hover
  bool unconstrained = true;  ///< every in-grid heading allowed: at episode start, after a hover
};

/// Allowed actions as bits 0..8 (bit 8 = hover).
struct ActionMask {
  std::uint16_t bits = 0;

  bool allows(Action a) const { return (bits >> a) & 1U; }
  int count() const { return std::popcount(bits); }
  friend bool operator==(const ActionMask&, const ActionMask&) = default;
};

/// The action mask of MODEL §3 (paper Eq. 44): heading d is allowed when it is within 45
/// degrees of the last heading (d in {d'-1, d', d'+1} mod 8, waived while `unconstrained`) and
/// the next cell stays inside the grid. Hover is allowed only when no heading is.
ActionMask action_mask(const UavState& uav, const Grid& grid);

/// The state after `action` (assumed allowed): a heading moves one cell and becomes the last
/// heading; hover keeps cell and last heading and lifts the turn constraint.
UavState apply_action(const UavState& uav, Action action);

/// The default start cells: `count` cells spread evenly along the south edge,
/// x_i = round(i (N_x - 1) / (count - 1)) (the middle cell for one UAV); with more UAVs than
/// columns, row-major from (0, 0). (0,0), (12,0), (24,0) for 3 UAVs on 25 x 25.
std::vector<Cell> default_start_cells(int count, const Grid& grid);

/// The start cells of `cfg` (uav.start_cells, or the defaults when empty).
std::vector<Cell> start_cells(const MissionConfig& cfg);

/// Chebyshev distance max(|dx|, |dy|): cycles of flight from a to b ignoring the turn limit.
inline int chebyshev(Cell a, Cell b) {
  const int dx = a.x > b.x ? a.x - b.x : b.x - a.x;
  const int dy = a.y > b.y ? a.y - b.y : b.y - a.y;
  return dx > dy ? dx : dy;
}

}  // namespace cosearch::mission
