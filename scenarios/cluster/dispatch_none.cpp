// run() on a build without MPI: use_mpi() never lets a command get here.
#include "scenarios/cluster/dispatch.h"

#include <stdexcept>

namespace cosearch::scenarios::cluster {

bool available() { return false; }

Outcome run(const Grid& /*grid*/) {
  throw std::logic_error("cluster::run without MPI: call use_mpi() first");
}

}  // namespace cosearch::scenarios::cluster
