#pragma once

// What the native kernels (gemm_avx512.cpp, gemm_avx2.cpp) share: the k axis of a tile, the
// constants of the summation order that gemm.h documents (so both sum every output alike),
// and the empty product's epilogue. Internal to learning/nn.

#include <algorithm>

#include "learning/nn/gemm.h"

namespace cosearch::learning::gemm::detail {

/// The k axis of a tile: `count` blocks of `len` steps; block s starts at A offset off[s]
/// and steps by cas within the block, while B's rows run on through all blocks. A plain
/// product is one block of k steps.
struct KBlocks {
  Index count;
  Index len;
  const Index* off;
  Index cas;
};

/// nt's k blocks (gemm.h): 1024 k per block, or one block of all k when m <= kNtWholeRows.
inline constexpr Index kNtBlock = 1024;
inline constexpr Index kNtWholeRows = 4;
inline Index nt_block(Index m, Index k) { return m <= kNtWholeRows ? k : kNtBlock; }

/// C = the epilogue of an empty sum (k = 0), for nt.
inline void empty_sum(Index m, Index n, float* c, Index ldc, const Epilogue& e) {
  for (Index i = 0; i < m; ++i) {
    for (Index j = 0; j < n; ++j) {
      float s = e.accumulate ? c[i * ldc + j] : 0.0f;
      if (e.bias != nullptr) s += e.bias[j];
      if (e.relu) s = std::max(s, 0.0f);
      if (e.gate != nullptr && !(e.gate[i * e.ldg + j] > 0.0f)) s = 0.0f;
      c[i * ldc + j] = s;
    }
  }
}

}  // namespace cosearch::learning::gemm::detail
