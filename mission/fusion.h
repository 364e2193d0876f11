#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "des/random.h"
#include "mission/config.h"
#include "mission/grid.h"
#include "mission/sensor.h"
#include "mission/tpm.h"

namespace cosearch::mission {

/// The log-odds increments dQ_i a UAV has gathered and not yet delivered to the GCS: dense per
/// cell, with the list of cells touched so that nothing scans the whole grid.
struct PendingUpdates {
  std::vector<double> dq;                ///< per cell index; 0 where untouched
  std::vector<int> touched;              ///< cells with an increment, in first-touch order
  std::vector<std::uint8_t> is_touched;  ///< per cell index
};

/// Empty updates for `grid`, with room reserved for every cell (no allocation later).
PendingUpdates make_pending_updates(const Grid& grid);
/// Adds `dq` to cell `cell`'s pending increment.
void add_increment(PendingUpdates& u, int cell, double dq);
/// Drops every pending increment.
void clear(PendingUpdates& u);

/// T1 for one UAV (MODEL §3): draws a reading of every in-grid cell of the footprint at
/// `uav.cell` from the ground truth (one draw per cell, in footprint order, always, so the
/// stream does not depend on the map), adds its increment to the LTPM (clamped) and to
/// `pending`. With freeze_resolved a cell already resolved in the LTPM takes no increment.
/// Writes the cells whose LTPM changed to `changed` (room for the footprint) and returns
/// their number.
int sense(const UavState& uav, const TargetLayout& truth, const Footprint& footprint,
          const SensorConfig& sensor, const TpmModel& model, Tpm& ltpm, PendingUpdates& pending,
          des::Rng& rng, std::span<int> changed);

/// Scratch space of fuse_updates, sized once per grid.
struct FusionWork {
  std::vector<double> sum;          ///< per cell: sum_i mu_i dQ_i of this fusion
  std::vector<std::uint64_t> mark;  ///< per cell: epoch of the last fusion that touched it
  std::uint64_t epoch = 0;
  std::vector<int> cells;     ///< cells fused this time, in first-touch order
  std::vector<double> old_q;  ///< their GTPM value before the fusion
};
FusionWork make_fusion_work(const Grid& grid);

/// T3 (MODEL §3): GTPM(t+1) = clamp(GTPM(t) + sum_i mu_i dQ_i) over the cells that delivered
/// updates touch; with freeze_resolved, cells resolved in GTPM(t) stay as they are. Delivered
/// updates (mu_i = 1) are cleared; a failed UAV's are dropped, or kept for its next upload
/// when `retain_unsent`. On return `work.cells` / `work.old_q` list the cells fused and their
/// previous values (the caller updates its statistics from them).
void fuse_updates(Tpm& gtpm, std::span<PendingUpdates> pending, std::span<const std::uint8_t> mu,
                  const TpmModel& model, bool retain_unsent, FusionWork& work);

/// T4 (MODEL §3): every LTPM becomes the GTPM, copying only `cells` (those where any map may
/// differ: the cells sensed or fused this cycle).
void broadcast(const Tpm& gtpm, std::span<Tpm> ltpms, std::span<const int> cells);

}  // namespace cosearch::mission
