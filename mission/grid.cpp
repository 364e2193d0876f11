#include "mission/grid.h"

#include <cmath>

namespace cosearch::mission {

Grid make_grid(const AreaConfig& area) {
  return Grid{static_cast<int>(std::lround(area.width_m / area.cell_m)),
              static_cast<int>(std::lround(area.height_m / area.cell_m))};
}

ActionMask action_mask(const UavState& uav, const Grid& grid) {
  std::uint16_t bits = 0;
  for (int d = 0; d < kHeadingCount; ++d) {
    // MODEL §3 (a): |d - d(t-1)| <= 1 modulo 8, i.e. a turn of at most 45 degrees.
    const int diff = (d - uav.last_heading + kHeadingCount) % kHeadingCount;
    const bool turn_ok = uav.unconstrained || diff == 0 || diff == 1 || diff == kHeadingCount - 1;
    // MODEL §3 (b): the next cell stays inside the grid.
    if (turn_ok && grid.contains(step(uav.cell, d))) bits |= static_cast<std::uint16_t>(1U << d);
  }
  if (bits == 0) bits = static_cast<std::uint16_t>(1U << kHover);
  return ActionMask{bits};
}

UavState apply_action(const UavState& uav, Action action) {
  UavState next = uav;
  if (action == kHover) {
    next.hovered = true;
    next.unconstrained = true;
  } else {
    next.cell = step(uav.cell, action);
    next.last_heading = action;
    next.hovered = false;
    next.unconstrained = false;
  }
  return next;
}

std::vector<Cell> default_start_cells(int count, const Grid& grid) {
  std::vector<Cell> out;
  if (count <= 0) return out;
  out.reserve(static_cast<std::size_t>(count));
  if (count > grid.nx) {
    for (int i = 0; i < count; ++i) out.push_back(grid.cell(i % grid.cells()));
    return out;
  }
  if (count == 1) {
    out.push_back(Cell{(grid.nx - 1) / 2, 0});
    return out;
  }
  for (int i = 0; i < count; ++i) {
    const double x = static_cast<double>(i) * (grid.nx - 1) / (count - 1);
    out.push_back(Cell{static_cast<int>(std::lround(x)), 0});
  }
  return out;
}

std::vector<Cell> start_cells(const MissionConfig& cfg) {
  if (!cfg.uav.start_cells.empty()) return cfg.uav.start_cells;
  return default_start_cells(cfg.uav.count, make_grid(cfg.area));
}

}  // namespace cosearch::mission
