// The AVX-512 kernels (compiled in when the target has AVX-512F; gemm_avx2.cpp and
// gemm_eigen.cpp hold the others). The summation order of every output is the contract
// written in gemm.h, shared with the AVX2 kernels.

#include "learning/nn/gemm.h"
#include "learning/nn/gemm_common.h"

#if defined(__AVX512F__)

#include <algorithm>
#include <cstdint>
#include <immintrin.h>

namespace cosearch::learning::gemm {

using detail::KBlocks;

const char* kernels() { return "avx512"; }

namespace {

// ---- C = A B: broadcast-FMA tiles of MR rows x NV vectors of 16 columns ------------------
// For every k, the NV vectors of B's row k are loaded once and each of the MR values A(i,k)
// is broadcast against them: MR * NV accumulators (at most 26 of the 32 zmm registers),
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
void nn_tile(const KBlocks& kb, const float* a, Index ras, const float* b, Index ldb, float* c,
             Index ldc, __mmask16 tail, const Epilogue& e, const float* gate, Index col) {
  __m512 acc[MR][NV];
#pragma GCC unroll 32
  for (int i = 0; i < MR; ++i) {
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) acc[i][v] = _mm512_setzero_ps();
  }
  const float* bk = b;
  for (Index s = 0; s < kb.count; ++s) {
    const float* ak = a + kb.off[s];
    for (Index kk = 0; kk < kb.len; ++kk, bk += ldb, ak += kb.cas) {
      __m512 bv[NV];
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) {
        bv[v] =
            v == NV - 1 ? _mm512_maskz_loadu_ps(tail, bk + 16 * v) : _mm512_loadu_ps(bk + 16 * v);
      }
#pragma GCC unroll 32
      for (int i = 0; i < MR; ++i) {
        const __m512 ai = _mm512_set1_ps(ak[i * ras]);
#pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) acc[i][v] = _mm512_fmadd_ps(ai, bv[v], acc[i][v]);
      }
    }
  }
#pragma GCC unroll 32
  for (int i = 0; i < MR; ++i) {
    float* ci = c + i * ldc;
    const float* gi = gate != nullptr ? gate + i * e.ldg : nullptr;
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

// The most rows a tile of NV vectors takes: MR * NV accumulators plus NV vectors of B and
// one broadcast within the 32 registers. 13 x 2 and 26 x 1 tile a 25-cell row of a
// convolution in two tiles or one.
template <int NV>
constexpr int nn_rows() {
  return NV == 4 ? 6 : (NV == 3 ? 8 : (NV == 2 ? 13 : 26));
}

// A tile of `rows` rows (1 <= rows <= nn_rows<NV>()), dispatched to its compiled size.
template <int NV, int R = nn_rows<NV>()>
void nn_tile_of(Index rows, const KBlocks& kb, const float* a, Index ras, const float* b, Index ldb,
                float* c, Index ldc, __mmask16 tail, const Epilogue& e, const float* gate,
                Index col) {
  if constexpr (R > 0) {
    if (rows == R) {
      nn_tile<R, NV>(kb, a, ras, b, ldb, c, ldc, tail, e, gate, col);
    } else {
      nn_tile_of<NV, R - 1>(rows, kb, a, ras, b, ldb, c, ldc, tail, e, gate, col);
    }
  }
}

inline void prefetch(const float* p) {
  _mm_prefetch(reinterpret_cast<const char*>(p), _MM_HINT_T0);
}

// One column block [col, col + 16 NV) (the last vector masked by `tail`) of every row
// block: each row block in as few tiles as its size needs, of sizes differing by at most
// one (25 rows of 2 vectors: 13 + 12, not 13 + 12 + a latency-bound single row).
//
// Prefetches: the tiles of a block read the same k x 16 NV panel of B, which for a wide
// layer (a gradient against 20,000 inputs) is k short pieces of rows 80 KB apart: no
// hardware prefetcher follows that, and the first tile would wait on each of them. So each
// tile prefetches its share of the next block's panel (`next`: there is one), and the next
// tile's rows of C and of the gate, which are as scattered.
template <int NV>
void nn_block(Index m, const KBlocks& kb, const float* a, Index rows, const Index* row_off,
              Index ras, const float* b, Index ldb, float* c, Index ldc, __mmask16 tail,
              const Epilogue& e, Index col, bool next) {
  constexpr Index kMr = nn_rows<NV>();
  const Index tiles = (rows + kMr - 1) / kMr;
  const Index base = rows / tiles;
  const Index extra = rows % tiles;
  const Index k = kb.count * kb.len;
  const Index all_tiles = m / rows * tiles;
  const float* panel = b + col + 16 * NV;  // the next block's
  Index done = 0;
  for (Index r0 = 0; r0 < m; r0 += rows) {
    const float* ar = a + (row_off != nullptr ? row_off[r0 / rows] : r0 * ras);
    Index i = 0;
    for (Index t = 0; t < tiles; ++t, ++done) {
      const Index h = base + (t < extra ? 1 : 0);
      const Index row = r0 + i;
      if (next) {
        for (Index q = done * k / all_tiles; q < (done + 1) * k / all_tiles; ++q) {
#pragma GCC unroll 4
          for (int v = 0; v < NV; ++v) prefetch(panel + q * ldb + 16 * v);
        }
      }
      const Index after = row + h;  // the next tile's first row, if it has base + 1 rows
      if (after + base + 1 <= m) {
        for (Index q = after; q <= after + base; ++q) {
#pragma GCC unroll 4
          for (int v = 0; v < NV; ++v) {
            prefetch(c + q * ldc + col + 16 * v);
            if (e.gate != nullptr) prefetch(e.gate + q * e.ldg + col + 16 * v);
          }
        }
      }
      nn_tile_of<NV>(h, kb, ar + i * ras, ras, b + col, ldb, c + row * ldc + col, ldc, tail, e,
                     e.gate != nullptr ? e.gate + row * e.ldg + col : nullptr, col);
      i += h;
    }
  }
}

__mmask16 lanes(Index n) { return n >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << n) - 1u); }

// ---- C = A B^T: dot products of rows, MR rows of A x NR rows of B ------------------------
// Per 16 k: MR + NR loads and MR*NR FMAs into lane-wise partial sums, reduced at the end of
// each k block (detail::kNtBlock: the NR rows of B stay in L1, A's block in L2).

// Lane q = the sum of the 16 lanes of v[q] for q < N (N <= 16), by a transposing tree: each
// step adds two vectors' halves side by side (256-bit halves, 128-bit lanes, pairs, then
// neighbours), so that 16 sums take 30 shuffles and 15 adds rather than 64 and 64 one by
// one. The order of each sum is fixed: ((l0 + l8) + (l4 + l12)) + ... as the steps pair them.
template <int N>
inline __m512 lane_sums(const __m512* v) {
  static_assert(N > 0 && N <= 16);
  constexpr __mmask16 kAll = 0xFFFF;
  const __m512 zero = _mm512_setzero_ps();
  __m512 r[8], u[4], x[2];
#pragma GCC unroll 8
  for (int p = 0; p < 8; ++p) {
    const __m512 a = 2 * p < N ? v[2 * p] : zero;
    const __m512 b = 2 * p + 1 < N ? v[2 * p + 1] : zero;
    // [a0+a2 | a1+a3 | b0+b2 | b1+b3] in 128-bit lanes: a's half, then b's.
    r[p] = _mm512_add_ps(_mm512_mask_shuffle_f32x4(a, kAll, a, b, 0x44),
                         _mm512_mask_shuffle_f32x4(a, kAll, a, b, 0xEE));
  }
#pragma GCC unroll 4
  for (int q = 0; q < 4; ++q) {
    // 128-bit lane l: the four partial sums of input 4q + l.
    u[q] = _mm512_add_ps(_mm512_mask_shuffle_f32x4(r[2 * q], kAll, r[2 * q], r[2 * q + 1], 0x88),
                         _mm512_mask_shuffle_f32x4(r[2 * q], kAll, r[2 * q], r[2 * q + 1], 0xDD));
  }
#pragma GCC unroll 2
  for (int h = 0; h < 2; ++h) {
    // Lane l: two partial sums of input 8h + l, then two of input 8h + 4 + l.
    x[h] = _mm512_add_ps(_mm512_mask_shuffle_ps(u[2 * h], kAll, u[2 * h], u[2 * h + 1], 0x44),
                         _mm512_mask_shuffle_ps(u[2 * h], kAll, u[2 * h], u[2 * h + 1], 0xEE));
  }
  // Element 4l + e: input 4e + l; the permutation puts input q at element q.
  const __m512 z = _mm512_add_ps(_mm512_mask_shuffle_ps(x[0], kAll, x[0], x[1], 0x88),
                                 _mm512_mask_shuffle_ps(x[0], kAll, x[0], x[1], 0xDD));
  const __m512i order = _mm512_setr_epi32(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
  return _mm512_mask_permutexvar_ps(z, kAll, order, z);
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
  // The MR x NR sums in two vectors (row-major order), then row by row in vector form.
  static_assert(MR * NR <= 32);
  constexpr int kN = MR * NR;
  const __m512* flat = &acc[0][0];
  const __m512 lo = lane_sums<(kN < 16 ? kN : 16)>(flat);
  __m512 hi = _mm512_setzero_ps();
  if constexpr (kN > 16) hi = lane_sums<kN - 16>(flat + 16);
  const __mmask16 m = __mmask16((1u << NR) - 1u);
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
#pragma GCC unroll 8
  for (int i = 0; i < MR; ++i) {
    float* ci = c + i * ldc;
    __m512 r = _mm512_permutex2var_ps(lo, _mm512_add_epi32(iota, _mm512_set1_epi32(i * NR)), hi);
    if (!first || e.accumulate) r = _mm512_add_ps(_mm512_maskz_loadu_ps(m, ci), r);
    if (last) {
      if (e.bias != nullptr) r = _mm512_add_ps(r, _mm512_maskz_loadu_ps(m, e.bias + col));
      if (e.relu) r = _mm512_max_ps(r, _mm512_setzero_ps());
      if (e.gate != nullptr) {
        const __mmask16 pos =
            _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(m, e.gate + (row + i) * e.ldg + col),
                               _mm512_setzero_ps(), _CMP_GT_OQ);
        r = _mm512_maskz_mov_ps(pos, r);
      }
    }
    _mm512_mask_storeu_ps(ci, m, r);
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

void nt_any(Index rows, Index cols, Index k, const float* a, Index lda, const float* b, Index ldb,
            float* c, Index ldc, bool first, bool last, const Epilogue& e, Index row, Index col) {
  switch (rows) {
    case 4:
      nt_edge<4>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col);
      break;
    case 3:
      nt_edge<3>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col);
      break;
    case 2:
      nt_edge<2>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col);
      break;
    case 1:
      nt_edge<1>(cols, k, a, lda, b, ldb, c, ldc, first, last, e, row, col);
      break;
    default:
      break;
  }
}

}  // namespace

namespace {

// Every column block of C over the row blocks [0, m) in steps of `rows`.
void nn_columns(Index m, Index n, const KBlocks& kb, const float* a, Index rows,
                const Index* row_off, Index ras, const float* b, Index ldb, float* c, Index ldc,
                const Epilogue& e) {
  if (n % 64 != 0 && n % 48 == 0) {
    // e.g. 144 = 9 Cin columns of a 16-channel im2col: three whole 48-column blocks rather
    // than two of 64 and a thin one of 16.
    for (Index j = 0; j < n; j += 48) {
      nn_block<3>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, 0xFFFF, e, j, j + 48 < n);
    }
    return;
  }
  Index j = 0;
  for (; j + 64 <= n; j += 64) {
    nn_block<4>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, 0xFFFF, e, j, j + 64 < n);
  }
  for (; j + 32 <= n; j += 32) {
    nn_block<2>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, 0xFFFF, e, j, j + 32 < n);
  }
  if (j < n) {
    const Index rest = n - j;
    if (rest > 16) {
      nn_block<2>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, lanes(rest - 16), e, j, false);
    } else {
      nn_block<1>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, lanes(rest), e, j, false);
    }
  }
}

}  // namespace

void nn(Index m, Index n, Index k, const float* a, Index ras, Index cas, const float* b, Index ldb,
        float* c, Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  const Index zero = 0;
  const KBlocks kb{.count = k > 0 ? 1 : 0, .len = k, .off = &zero, .cas = cas};
  nn_columns(m, n, kb, a, m, nullptr, ras, b, ldb, c, ldc, e);
}

void nn_gather(Index m, Index n, Index k, const float* a, const Gather& g, const float* b,
               Index ldb, float* c, Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  const KBlocks kb{.count = k > 0 ? k / g.len : 0, .len = g.len, .off = g.k_off, .cas = g.cas};
  nn_columns(m, n, kb, a, g.rows, g.row_off, g.ras, b, ldb, c, ldc, e);
}

void nt(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
        Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  if (k <= 0) {
    detail::empty_sum(m, n, c, ldc, e);
    return;
  }
  // Per k block: each kNtNr rows of B (in L1) against all rows of A (the block in L2). A
  // single row tile (a rollout step) has no A to keep: it streams whole rows of B instead,
  // which the prefetchers follow better than short pieces of many rows.
  const Index block = detail::nt_block(m, k);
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

}  // namespace cosearch::learning::gemm

#endif  // __AVX512F__
