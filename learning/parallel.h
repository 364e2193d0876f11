#pragma once

namespace cosearch::learning {

/// The learner's thread count: Eigen's GEMM threads and the loops over independent networks
/// (per-agent actors and critics run side by side). Results are reproducible for a given
/// count: work is split by network, never inside a reduction. The default is 1 (linking
/// learning also sets Eigen to one thread, instead of Eigen's every-core default).
void set_num_threads(int n);
int num_threads();

}  // namespace cosearch::learning
