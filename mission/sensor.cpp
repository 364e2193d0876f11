#include "mission/sensor.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace cosearch::mission {

Footprint make_footprint(double radius_m, double cell_m) {
  Footprint fp;
  const double r_cells = radius_m / cell_m;
  const int reach = static_cast<int>(std::floor(r_cells * (1.0 + 1e-9)));
  const double r2 = r_cells * r_cells * (1.0 + 1e-9);
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      if (static_cast<double>(dx * dx + dy * dy) <= r2) {
        fp.offsets.push_back(Cell{dx, dy});
        fp.reach = std::max(fp.reach, std::abs(dx));
      }
    }
  }
  return fp;
}

int observed_cells(Cell at, const Footprint& footprint, const Grid& grid, std::span<int> out) {
  int n = 0;
  for (Cell o : footprint.offsets) {
    const Cell c{at.x + o.x, at.y + o.y};
    if (grid.contains(c)) out[static_cast<std::size_t>(n++)] = grid.index(c);
  }
  return n;
}

}  // namespace cosearch::mission
