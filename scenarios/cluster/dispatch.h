#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace cosearch::scenarios::cluster {

/// This process's place in an MPI job, read from the launcher's environment (Open MPI's
/// OMPI_COMM_WORLD_RANK / OMPI_COMM_WORLD_SIZE, else PMI_RANK / PMI_SIZE): rank 0 of 1 when
/// no launcher started it.
struct Place {
  int rank = 0;
  int size = 1;
  bool launched = false;  ///< started by mpirun (or srun) at all, even with -np 1
};
Place place_from_env();

/// True when this build has MPI (CMake found Boost.MPI: COSEARCH_MPI).
bool available();

/// True when the grid commands should hand their cells to run(): launched by mpirun. Throws
/// InputError saying how to get MPI when launched by mpirun on a build without it (otherwise
/// every rank would run the whole grid into the same database).
bool use_mpi();

/// What one cell produced, sent from the rank that ran it to rank 0.
struct CellResult {
  int status = 0;               ///< 0: done; anything else: failed
  std::string message;          ///< why it failed
  std::vector<double> figures;  ///< small numbers for rank 0's summary (sweep totals)
  std::string bytes;            ///< the cell's part database, the whole file
};

/// A grid of independent cells, the same on every rank (each rank expands the same command
/// line), with expected costs and dependencies (a cell starts when its deps are done).
struct Grid {
  std::vector<double> cost_s;                  ///< expected seconds per cell: longest first
  std::vector<std::vector<std::size_t>> deps;  ///< empty, or per cell: cells it waits for
  std::vector<char> todo;                      ///< empty (all), or 1 for the cells to run
  std::vector<char> done_before;               ///< empty, or 1 for cells done by an earlier run
  int jobs = 1;                                ///< cells at once on each rank
  /// take() is called in cell order (each result waits for the cells before it), so the
  /// results database gets its rows in the same order as a one-process run with --jobs 1.
  bool in_order = false;
  /// Runs one cell; called on any rank, from a thread of its own (jobs of them at once).
  std::function<CellResult(std::size_t cell)> run;
  /// Rank 0 only, on its main thread: records a cell's result (writes the database). Returns
  /// false when recording failed (the cell counts as failed).
  std::function<bool(std::size_t cell, CellResult& result)> take;
  /// Rank 0 only: a cell failed (status != 0, its rank died twice, or take() said no).
  std::function<void(std::size_t cell, const std::string& why)> on_failed;
  /// Polled: true once a signal asked to stop (no new cell starts).
  std::function<bool()> stop;
};

/// What run() did (meaningful on rank 0; other ranks get root = false).
struct Outcome {
  bool root = true;
  int ranks = 1;
  int done = 0;        ///< recorded by take()
  int failed = 0;      ///< failed or lost twice: not recorded
  int blocked = 0;     ///< never started: a cell they wait for failed
  int rerun = 0;       ///< handed out again because the rank running them died
  int lost_ranks = 0;  ///< ranks that died or fell silent during the run
  int not_started = 0; ///< left when a stop was asked
  bool stopped = false;
};

/// Runs the cells of `grid` over the ranks of the MPI job: rank 0 hands the ready cells out
/// one at a time, longest expected first, to whichever rank has a free slot (its own included,
/// unless COSEARCH_MPI_ROOT_JOBS=0), and records every result itself; the other ranks run
/// cells and send the results back, with a heartbeat each second. A rank that dies (its PID
/// gone, on rank 0's host; or silent for COSEARCH_MPI_TIMEOUT_S seconds, default 60) loses
/// only the cells in its hands: each is handed out once more, and recorded as failed if it is
/// lost a second time. Needs `mpirun --enable-recovery` for the job to survive a rank's death
/// (docs/CLUSTER.md). Returns on every rank when the grid is finished.
Outcome run(const Grid& grid);

}  // namespace cosearch::scenarios::cluster
