#include "learning/nn/gemm.h"

#include <algorithm>
#include <cstdint>

#if defined(__AVX512F__)
#include <immintrin.h>
#else
#include <Eigen/Core>
#endif

namespace cosearch::learning::gemm {

#if defined(__AVX512F__)

bool native_kernels() { return true; }

namespace {

// ---- C = A B: broadcast-FMA tiles of MR rows x NV vectors of 16 columns ------------------
// For every k, the NV vectors of B's row k are loaded once and each of the MR values A(i,k)
// is broadcast against them: MR * NV accumulators (at most 24 of the 32 zmm registers), 
// MR*NV FMAs per NV + MR loads. The last vector of a tile may be partial (mask `tail`).

inline __m512 finish(__m512 r, const Epilogue& e, const float* c, const float* bias,
                     const float* gate, __mmask16 m) {
  if (e.accumulate) r = _mm512_add_ps(r, _mm512_maskz_loadu_ps(m, c));
  if (bias != nullptr) r = _mm512_add_ps(r, _mm512_maskz_loadu_ps(m, bias));
  if (e.relu) r = _mm512_max_ps(r, _mm512_setzero_ps());
  if (gate != nullptr) {
    const __mmask16 pos =
        _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(m, gate), _mm512_setzero_ps(), _CMP_GT_OQ);
    r = _mm512_maskz_mov_ps(pos, r);
  }
  return r;
}

template <int MR, int NV>
void nn_tile(Index k, const float* a, Index ras, Index cas, const float* b, Index ldb,
             float* c, Index ldc, __mmask16 tail, const Epilogue& e, Index col) {
  __m512 acc[MR][NV];
#pragma GCC unroll 32
  for (int i = 0; i < MR; ++i) {
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) acc[i][v] = _mm512_setzero_ps();
  }
  for (Index kk = 0; kk < k; ++kk) {
    const float* bk = b + kk * ldb;
    __m512 bv[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      bv[v] = v == NV - 1 ? _mm512_maskz_loadu_ps(tail, bk + 16 * v) : _mm512_loadu_ps(bk + 16 * v);
    }
    const float* ak = a + kk * cas;
#pragma GCC unroll 32
    for (int i = 0; i < MR; ++i) {
      const __m512 ai = _mm512_set1_ps(ak[i * ras]);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[i][v] = _mm512_fmadd_ps(ai, bv[v], acc[i][v]);
    }
  }
#pragma GCC unroll 32
  for (int i = 0; i < MR; ++i) {
    float* ci = c + i * ldc;
    const float* gi = e.gate != nullptr ? e.gate + i * e.ldg : nullptr;
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      const __mmask16 m = v == NV - 1 ? tail : __mmask16(0xFFFF);
      const float* bias = e.bias != nullptr ? e.bias + col + 16 * v : nullptr;
      const __m512 r =
          finish(acc[i][v], e, ci + 16 * v, bias, gi != nullptr ? gi + 16 * v : nullptr, m);
      _mm512_mask_storeu_ps(ci + 16 * v, m, r);
    }
  }
}

template <int NV>
constexpr int nn_rows() {
  return NV == 4 ? 6 : (NV == 3 ? 8 : (NV == 2 ? 12 : 24));
}

// The remainder rows (fewer than a tile's MR) of one column block.
template <int NV, int R = nn_rows<NV>() - 1>
void nn_rest(Index rows, Index k, const float* a, Index ras, Index cas, const float* b, Index ldb,
             float* c, Index ldc, __mmask16 tail, const Epilogue& e, Index col) {
  if constexpr (R > 0) {
    if (rows == R) {
      nn_tile<R, NV>(k, a, ras, cas, b, ldb, c, ldc, tail, e, col);
    } else {
      nn_rest<NV, R - 1>(rows, k, a, ras, cas, b, ldb, c, ldc, tail, e, col);
    }
  }
}

// All rows of one column block [col, col + 16 NV) (the last vector masked by `tail`).
template <int NV>
void nn_block(Index m, Index k, const float* a, Index ras, Index cas, const float* b, Index ldb,
              float* c, Index ldc, __mmask16 tail, const Epilogue& e, Index col) {
  constexpr int kMr = nn_rows<NV>();
  Epilogue ei = e;
  Index i = 0;
  for (; i + kMr <= m; i += kMr) {
    ei.gate = e.gate != nullptr ? e.gate + i * e.ldg + col : nullptr;
    nn_tile<kMr, NV>(k, a + i * ras, ras, cas, b + col, ldb, c + i * ldc + col, ldc, tail, ei,
                     col);
  }
  if (i < m) {
    ei.gate = e.gate != nullptr ? e.gate + i * e.ldg + col : nullptr;
    nn_rest<NV>(m - i, k, a + i * ras, ras, cas, b + col, ldb, c + i * ldc + col, ldc, tail, ei,
                col);
  }
}

__mmask16 lanes(Index n) { return n >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << n) - 1u); }

// ---- C = A B^T: dot products of rows, MR rows of A x NR rows of B ------------------------
// Per 16 k: MR + NR loads and MR*NR FMAs into lane-wise partial sums, reduced at the end of
// each k block (kNtBlock: the NR rows of B stay in L1, A's block in L2).

constexpr Index kNtBlock = 1024;

// The sum of the 16 lanes, in a fixed order (halves, quarters, pairs, neighbours). The
// masked forms with all lanes set: GCC 12 flags the plain ones' undefined source operand.
inline float lane_sum(__m512 v) {
  constexpr __mmask16 kAll = 0xFFFF;
  v = _mm512_add_ps(v, _mm512_mask_shuffle_f32x4(v, kAll, v, v, 0x4E));
  v = _mm512_add_ps(v, _mm512_mask_shuffle_f32x4(v, kAll, v, v, 0xB1));
  v = _mm512_add_ps(v, _mm512_mask_permute_ps(v, kAll, v, 0x4E));
  v = _mm512_add_ps(v, _mm512_mask_permute_ps(v, kAll, v, 0xB1));
  return _mm512_cvtss_f32(v);
}

template <int MR, int NR>
void nt_tile(Index k, const float* a, Index lda, const float* b, Index ldb, float* c, Index ldc,
             bool first, bool last, const Epilogue& e, Index row, Index col) {
  __m512 acc[MR][NR];
#pragma GCC unroll 8
  for (int i = 0; i < MR; ++i) {
#pragma GCC unroll 8
    for (int j = 0; j < NR; ++j) acc[i][j] = _mm512_setzero_ps();
  }
  Index kk = 0;
  for (; kk + 16 <= k; kk += 16) {
    __m512 av[MR];
#pragma GCC unroll 8
    for (int i = 0; i < MR; ++i) av[i] = _mm512_loadu_ps(a + i * lda + kk);
#pragma GCC unroll 8
    for (int j = 0; j < NR; ++j) {
      __m512 bj = _mm512_loadu_ps(b + j * ldb + kk);
      // Keep the row in a register: GCC would otherwise fold the load into each of the MR
      // FMAs, and the loads, not the FMAs, would bound the loop.
      __asm__("" : "+v"(bj));
#pragma GCC unroll 8
      for (int i = 0; i < MR; ++i) acc[i][j] = _mm512_fmadd_ps(av[i], bj, acc[i][j]);
    }
  }
  if (kk < k) {
    const __mmask16 m = lanes(k - kk);
    __m512 av[MR];
#pragma GCC unroll 8
    for (int i = 0; i < MR; ++i) av[i] = _mm512_maskz_loadu_ps(m, a + i * lda + kk);
#pragma GCC unroll 8
    for (int j = 0; j < NR; ++j) {
      const __m512 bj = _mm512_maskz_loadu_ps(m, b + j * ldb + kk);
#pragma GCC unroll 8
      for (int i = 0; i < MR; ++i) acc[i][j] = _mm512_fmadd_ps(av[i], bj, acc[i][j]);
    }
  }
#pragma GCC unroll 8
  for (int i = 0; i < MR; ++i) {
#pragma GCC unroll 8
    for (int j = 0; j < NR; ++j) {
      float& out = c[i * ldc + j];
      float s = lane_sum(acc[i][j]);
      if (!first || e.accumulate) s = out + s;
      if (last) {
        if (e.bias != nullptr) s += e.bias[col + j];
        if (e.relu) s = std::max(s, 0.0f);
        if (e.gate != nullptr && !(e.gate[(row + i) * e.ldg + col + j] > 0.0f)) s = 0.0f;
      }
      out = s;
    }
  }
}

constexpr int kNtMr = 4;
constexpr int kNtNr = 6;

// Rows [0, rows) of A (rows <= kNtMr) against rows [0, cols) of B (cols <= kNtNr).
template <int MR, int NR = kNtNr>
void nt_edge(Index cols, Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
             Index ldc, bool first, bool last, const Epilogue& e, Index row, Index col) {
  if constexpr (NR > 0) {
    if (cols == NR) {
      nt_tile<MR, NR>(k, a, lda, b, ldb, c, ldc, first, last, e, row, col);
    } else {
      nt_edge<MR, NR - 1>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col);
    }
  }
}

void nt_any(Index rows, Index cols, Index k, const float* a, Index lda, const float* b,
            Index ldb, float* c, Index ldc, bool first, bool last, const Epilogue& e, Index row,
            Index col) {
  switch (rows) {
    case 4: nt_edge<4>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col); break;
    case 3: nt_edge<3>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col); break;
    case 2: nt_edge<2>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col); break;
    case 1: nt_edge<1>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col); break;
    default: break;
  }
}

}  // namespace

void nn(Index m, Index n, Index k, const float* a, Index ras, Index cas, const float* b,
        Index ldb, float* c, Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  if (n % 64 != 0 && n % 48 == 0) {
    // e.g. 144 = 9 Cin columns of a 16-channel im2col: three whole 48-column blocks rather
    // than two of 64 and a thin one of 16.
    for (Index j = 0; j < n; j += 48) nn_block<3>(m, k, a, ras, cas, b, ldb, c, ldc, 0xFFFF, e, j);
    return;
  }
  Index j = 0;
  for (; j + 64 <= n; j += 64) nn_block<4>(m, k, a, ras, cas, b, ldb, c, ldc, 0xFFFF, e, j);
  for (; j + 32 <= n; j += 32) nn_block<2>(m, k, a, ras, cas, b, ldb, c, ldc, 0xFFFF, e, j);
  if (j < n) {
    const Index rest = n - j;
    if (rest > 16) {
      nn_block<2>(m, k, a, ras, cas, b, ldb, c, ldc, lanes(rest - 16), e, j);
    } else {
      nn_block<1>(m, k, a, ras, cas, b, ldb, c, ldc, lanes(rest), e, j);
    }
  }
}

void nt(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
        float* c, Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  if (k <= 0) {
    // An empty sum: the epilogue alone.
    for (Index i = 0; i < m; ++i) {
      for (Index j = 0; j < n; ++j) {
        float s = e.accumulate ? c[i * ldc + j] : 0.0f;
        if (e.bias != nullptr) s += e.bias[j];
        if (e.relu) s = std::max(s, 0.0f);
        if (e.gate != nullptr && !(e.gate[i * e.ldg + j] > 0.0f)) s = 0.0f;
        c[i * ldc + j] = s;
      }
    }
    return;
  }
  // Per k block: each kNtNr rows of B (in L1) against all rows of A (the block in L2). A
  // single row tile (a rollout step) has no A to keep: it streams whole rows of B instead,
  // which the prefetchers follow better than short pieces of many rows.
  const Index block = m <= kNtMr ? k : kNtBlock;
  for (Index k0 = 0; k0 < k; k0 += block) {
    const Index kb = std::min(block, k - k0);
    const bool first = k0 == 0;
    const bool last = k0 + kb == k;
    for (Index j = 0; j < n; j += kNtNr) {
      const Index cols = std::min<Index>(kNtNr, n - j);
      const float* bj = b + j * ldb + k0;
      Index i = 0;
      if (cols == kNtNr) {
        for (; i + kNtMr <= m; i += kNtMr) {
          nt_tile<kNtMr, kNtNr>(kb, a + i * lda + k0, lda, bj, ldb, c + i * ldc + j, ldc, first,
                                last, e, i, j);
        }
      }
      for (; i < m; i += kNtMr) {
        nt_any(std::min<Index>(kNtMr, m - i), cols, kb, a + i * lda + k0, lda, bj, ldb,
               c + i * ldc + j, ldc, first, last, e, i, j);
      }
    }
  }
}

#else  // no AVX-512: Eigen

bool native_kernels() { return false; }

namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Strided = Eigen::Map<const RowMajor, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
using Out = Eigen::Map<RowMajor, 0, Eigen::OuterStride<>>;

void apply(Out& out, const RowMajor& s, Index m, Index n, const Epilogue& e) {
  if (e.accumulate) {
    out += s;
  } else {
    out = s;
  }
  for (Index i = 0; i < m; ++i) {
    for (Index j = 0; j < n; ++j) {
      float v = out(i, j);
      if (e.bias != nullptr) v += e.bias[j];
      if (e.relu) v = std::max(v, 0.0f);
      if (e.gate != nullptr && !(e.gate[i * e.ldg + j] > 0.0f)) v = 0.0f;
      out(i, j) = v;
    }
  }
}

}  // namespace

void nn(Index m, Index n, Index k, const float* a, Index ras, Index cas, const float* b,
        Index ldb, float* c, Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  Out out(c, m, n, Eigen::OuterStride<>(ldc));
  RowMajor s = RowMajor::Zero(m, n);
  if (k > 0) {
    const Strided am(a, m, k, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(ras, cas));
    const Strided bm(b, k, n, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(ldb, 1));
    s.noalias() = am * bm;
  }
  apply(out, s, m, n, e);
}

void nt(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
        float* c, Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  Out out(c, m, n, Eigen::OuterStride<>(ldc));
  RowMajor s = RowMajor::Zero(m, n);
  if (k > 0) {
    const Strided am(a, m, k, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(lda, 1));
    const Strided bm(b, n, k, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(ldb, 1));
    s.noalias() = am * bm.transpose();
  }
  apply(out, s, m, n, e);
}

#endif

}  // namespace cosearch::learning::gemm
