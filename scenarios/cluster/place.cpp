// Where this process sits in an MPI job, from the launcher's environment: the same code on a
// build with MPI and without it (scenarios/cluster/dispatch.h).
#include "scenarios/cluster/dispatch.h"

#include <cstdlib>
#include <string>
#include <utility>

#include "des/error.h"

namespace cosearch::scenarios::cluster {
namespace {

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  try {
    return std::stoi(v);
  } catch (const std::exception&) {
    return fallback;
  }
}

}  // namespace

Place place_from_env() {
  Place p;
  // Open MPI's mpirun sets OMPI_COMM_WORLD_*; MPICH's and Slurm's PMI launchers PMI_*.
  for (const auto& [size, rank] : {std::pair{"OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"},
                                   std::pair{"PMI_SIZE", "PMI_RANK"}}) {
    const int n = env_int(size, 0);
    if (n >= 1) {
      p.size = n;
      p.rank = env_int(rank, 0);
      p.launched = true;
      return p;
    }
  }
  return p;
}

bool use_mpi() {
  const Place p = place_from_env();
  if (!p.launched) return false;
  if (!available()) {
    if (p.size == 1) return false;  // one rank: the ordinary one-process run
    throw InputError("", "mpirun", std::to_string(p.size) + " ranks",
                     "this cosearch was built without MPI, so every rank would run the whole "
                     "grid: install it (apt-get install libboost-mpi-dev openmpi-bin) and "
                     "configure with -DCOSEARCH_MPI=ON, or run without mpirun (--jobs N), or "
                     "use --shard I/N and cosearch merge (docs/CLUSTER.md)");
  }
  return true;
}

}  // namespace cosearch::scenarios::cluster
