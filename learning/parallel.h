#pragma once

namespace cosearch::learning {

/// The learner's thread count: Eigen's GEMM threads and the loops over independent networks
/// (per-agent actors and critics run side by side). Work is split by network, never inside
/// a reduction, so with the native kernels (nn/gemm.h) every count trains the same weights;
/// Eigen's products (the portable path) block by the count, so there only the same count
/// repeats a run. The default is 1 (linking learning also sets Eigen to one thread, instead
/// of Eigen's every-core default).
void set_num_threads(int n);
int num_threads();

}  // namespace cosearch::learning
