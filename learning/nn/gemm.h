#pragma once

#include <cstddef>

namespace cosearch::learning::gemm {

// Single-precision matrix products for the layers, without packing: every operand the
// layers pass is small enough (a weight panel, a chunk of samples) to be read from L1/L2 as
// it lies. Three implementations, chosen by the compile target: register-blocked FMA
// kernels for AVX-512 (gemm_avx512.cpp: about 220 GFLOP/s on one core of an AVX-512
// machine, where Eigen's packed GEMM reaches 120-150 on these shapes) and for AVX2 + FMA
// (gemm_avx2.cpp), and Eigen's products for any other target (gemm_eigen.cpp).
//
// The summation order of every output is fixed, independent of the thread count, of the
// tiling and of the other outputs, and the same in both native kernels, so an AVX-512 and
// an AVX2 machine compute the same bits (tests/learning/gemm_test.cpp checks each against a
// scalar loop of this order):
// - nn, nn_gather: s = fma(A(i,k-1), B(k-1,j), ... fma(A(i,0), B(0,j), 0)), k in order.
// - nt: k is cut into blocks of 1024 (one block of all k when m <= 4). In a block, 16
//   partial sums v[l] = fma-chains over the k = l (mod 16) in order (a short last group
//   adds 0 * 0 to the lanes past k), then t[e] = (v[e] + v[8+e]) + (v[4+e] + v[12+e]) for
//   e < 4 and s = (t[0] + t[2]) + (t[1] + t[3]); the blocks' sums are added to C in order.
// The Eigen path agrees with these to rounding only.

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

/// How nn_gather finds A in memory: a convolution's im2col matrix read where it lies, in the
/// padded input, instead of copied out. A(i, k) = a[row_off[i / rows] + (i % rows) * ras +
/// k_off[k / len] + (k % len) * cas]: the rows come in blocks of `rows` (one row of output
/// cells, or one kernel tap), the k axis in blocks of `len` (one tap's input channels, or
/// one row of cells). A tile of the kernels never spans two row blocks.
struct Gather {
  Index rows = 0;                  ///< rows per block, > 0; m is a multiple of it
  const Index* row_off = nullptr;  ///< m / rows offsets
  Index len = 0;                   ///< k per block, > 0; k is a multiple of it
  const Index* k_off = nullptr;    ///< k / len offsets
  Index ras = 0;                   ///< step between the rows of one block
  Index cas = 0;                   ///< step along k within one block
};

/// C (m x n, row stride ldc) = A B (see Epilogue) with A gathered as g says and B (k x n)
/// row-major with row stride ldb: the same fixed-order sum over k per output as nn.
void nn_gather(Index m, Index n, Index k, const float* a, const Gather& g, const float* b,
               Index ldb, float* c, Index ldc, const Epilogue& e = {});

/// C (m x n) = A B^T (see Epilogue) with A (m x k) and B (n x k) both row-major (row strides
/// lda, ldb): dot products of rows, for long k (a wide layer's forward pass).
void nt(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
        float* c, Index ldc, const Epilogue& e = {});

/// Which implementation is compiled in: "avx512", "avx2" or "eigen".
const char* kernels();

}  // namespace cosearch::learning::gemm
