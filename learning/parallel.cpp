#include "learning/parallel.h"

#include <algorithm>

#include <Eigen/Core>

namespace cosearch::learning {
namespace {
int g_threads = 1;
}

void set_num_threads(int n) {
  g_threads = std::max(1, n);
  Eigen::setNbThreads(g_threads);
}

int num_threads() { return g_threads; }

}  // namespace cosearch::learning
