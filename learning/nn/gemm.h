#pragma once

#include <cstddef>

namespace cosearch::learning::gemm {

// Single-precision matrix products for the layers, without packing: every operand the
// layers pass is small enough (a weight panel, a chunk of samples) to be read from L1/L2 as
// it lies. With AVX-512 the tiles are register-blocked FMA kernels (about 220 GFLOP/s on one
// core of the reference machine, where Eigen's packed GEMM reaches 120-150 on these shapes);
// without it the same calls run through Eigen. The results are deterministic: each output
// is one fixed-order sum over k, independent of the thread count and of the other outputs.

using Index = std::ptrdiff_t;

/// What happens to each output after its sum s = sum_k A(i,k) B(k,j):
/// c = [c +] s [+ bias[j]], then max(c, 0) if relu, then 0 where gate[i*ldg + j] <= 0
/// (a ReLU's backward pass: gate is the ReLU output).
struct Epilogue {
  bool accumulate = false;
  const float* bias = nullptr;
  bool relu = false;
  const float* gate = nullptr;
  Index ldg = 0;
};

/// C (m x n, row stride ldc) = A B (see Epilogue), with A(i,k) = a[i*ras + k*cas] (so a
/// transposed A is ras = 1, cas = its row stride) and B (k x n) row-major with row stride ldb.
void nn(Index m, Index n, Index k, const float* a, Index ras, Index cas, const float* b,
        Index ldb, float* c, Index ldc, const Epilogue& e = {});

/// C (m x n) = A B^T (see Epilogue) with A (m x k) and B (n x k) both row-major (row strides
/// lda, ldb): dot products of rows, for long k (a wide layer's forward pass).
void nt(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
        float* c, Index ldc, const Epilogue& e = {});

/// True when the register-blocked kernels are compiled in (AVX-512), false for Eigen.
bool native_kernels();

}  // namespace cosearch::learning::gemm
