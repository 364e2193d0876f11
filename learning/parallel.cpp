#include "learning/parallel.h"

#include <algorithm>

#include <Eigen/Core>

namespace cosearch::learning {
namespace {
int g_threads = 1;
// Eigen's own default is every core (OpenMP); on a shared machine its GEMM barriers then
// wait for descheduled threads, which made small updates 100x slower. The learner starts
// single-threaded; set_num_threads raises it.
const bool g_eigen_single_threaded = [] {
  Eigen::setNbThreads(1);
  return true;
}();
}  // namespace

void set_num_threads(int n) {
  g_threads = std::max(1, n);
  Eigen::setNbThreads(g_threads);
}

int num_threads() { return g_threads; }

}  // namespace cosearch::learning
