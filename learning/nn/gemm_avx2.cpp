// The AVX2 + FMA kernels (compiled in when the target has both but not AVX-512F, as on AMD
// Zen 1-3 and Intel Haswell to Alder Lake). They follow gemm_avx512.cpp's design with 8
// lanes and 16 registers instead of 16 and 32, and keep its summation order for every
// output (gemm.h), so the two give the same bits.

#include "learning/nn/gemm.h"
#include "learning/nn/gemm_common.h"

#if defined(__AVX2__) && defined(__FMA__) && !defined(__AVX512F__)

#include <algorithm>
#include <immintrin.h>
#include <vector>

namespace cosearch::learning::gemm {

using detail::KBlocks;

const char* kernels() { return "avx2"; }

namespace {

// The first n lanes (any n; <= 0 is none, >= 8 all) as a maskload/maskstore mask.
inline __m256i lanes(Index n) {
  const int count = static_cast<int>(std::clamp<Index>(n, 0, 8));
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(count), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

inline __m256 load(const float* p, bool partial, __m256i m) {
  return partial ? _mm256_maskload_ps(p, m) : _mm256_loadu_ps(p);
}

inline void store(float* p, __m256 v, bool partial, __m256i m) {
  if (partial) {
    _mm256_maskstore_ps(p, m, v);
  } else {
    _mm256_storeu_ps(p, v);
  }
}

inline void prefetch(const float* p) {
  _mm_prefetch(reinterpret_cast<const char*>(p), _MM_HINT_T0);
}

// ---- C = A B: broadcast-FMA tiles of MR rows x NV vectors of 8 columns -------------------
// For every k, the NV vectors of B's row k are loaded once and each of the MR values A(i,k)
// is broadcast against them: MR * NV accumulators (at most 13 of the 16 ymm registers). The
// last vector of a Tail tile is partial (mask `tail`).

template <int MR, int NV, bool Tail, bool Packed>
void nn_tile(const KBlocks& kb, const float* a, Index ras, const float* b, Index ldb, float* c,
             Index ldc, __m256i tail, const Epilogue& e, const float* gate, Index col) {
  __m256 acc[MR][NV];
#pragma GCC unroll 16
  for (int i = 0; i < MR; ++i) {
#pragma GCC unroll 3
    for (int v = 0; v < NV; ++v) acc[i][v] = _mm256_setzero_ps();
  }
  const float* bk = b;
  for (Index s = 0; s < kb.count; ++s) {
    const float* ak = a + kb.off[s];
    for (Index kk = 0; kk < kb.len; ++kk, bk += ldb, ak += kb.cas) {
      __m256 bv[NV];
#pragma GCC unroll 3
      for (int v = 0; v < NV; ++v) {
        bv[v] = load(bk + 8 * v, Tail && !Packed && v == NV - 1, tail);
        // In a register: GCC would otherwise fold the load into each of the MR FMAs, and
        // the loads (MR NV + MR per k, not NV + MR) would bound the loop.
        __asm__("" : "+x"(bv[v]));
      }
#pragma GCC unroll 16
      for (int i = 0; i < MR; ++i) {
        const __m256 ai = _mm256_broadcast_ss(ak + i * ras);
#pragma GCC unroll 3
        for (int v = 0; v < NV; ++v) acc[i][v] = _mm256_fmadd_ps(ai, bv[v], acc[i][v]);
      }
    }
  }
  const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 16
  for (int i = 0; i < MR; ++i) {
    float* ci = c + i * ldc;
    const float* gi = gate != nullptr ? gate + i * e.ldg : nullptr;
#pragma GCC unroll 3
    for (int v = 0; v < NV; ++v) {
      const bool partial = Tail && v == NV - 1;
      __m256 r = acc[i][v];
      if (e.accumulate) r = _mm256_add_ps(r, load(ci + 8 * v, partial, tail));
      if (e.bias != nullptr) r = _mm256_add_ps(r, load(e.bias + col + 8 * v, partial, tail));
      if (e.relu) r = _mm256_max_ps(r, zero);  // r > 0 ? r : +0, as vmaxps on 16 lanes
      if (gi != nullptr) {
        r = _mm256_and_ps(r, _mm256_cmp_ps(load(gi + 8 * v, partial, tail), zero, _CMP_GT_OQ));
      }
      store(ci + 8 * v, r, partial, tail);
    }
  }
}

// The most rows a tile of NV vectors takes: MR * NV accumulators plus NV vectors of B and
// one broadcast within the 16 registers. 13 x 1 tiles a 25-cell row of a convolution with
// 8 output channels in two tiles.
template <int NV>
constexpr int nn_rows() {
  return NV == 3 ? 4 : (NV == 2 ? 6 : 13);
}

// A tile of `rows` rows (1 <= rows <= nn_rows<NV>()), dispatched to its compiled size.
template <int NV, bool Tail, bool Packed, int R = nn_rows<NV>()>
void nn_tile_of(Index rows, const KBlocks& kb, const float* a, Index ras, const float* b, Index ldb,
                float* c, Index ldc, __m256i tail, const Epilogue& e, const float* gate,
                Index col) {
  if constexpr (R > 0) {
    if (rows == R) {
      nn_tile<R, NV, Tail, Packed>(kb, a, ras, b, ldb, c, ldc, tail, e, gate, col);
    } else {
      nn_tile_of<NV, Tail, Packed, R - 1>(rows, kb, a, ras, b, ldb, c, ldc, tail, e, gate, col);
    }
  }
}

// One column block [col, col + 8 NV) (the last vector masked by `tail` if Tail) of every
// row block: each row block in as few tiles as its size needs, of sizes differing by at
// most one. Each tile prefetches its share of the next block's panel of B (`next`: there is
// one) and the next tile's rows of C and of the gate, as gemm_avx512.cpp explains.
//
// With more than one tile, the k x 8 NV panel of B is first copied to a contiguous buffer
// (zeros past n), which the tiles then read in order: with 16 registers a tile reuses each
// row of B only 4-13 times, and k short pieces of rows far apart (a gradient against 5,000
// inputs) would be read from L2 by every tile, at half the FMA rate. The buffer is the
// thread's own and grows only, so a warm learner allocates nothing here.
template <int NV, bool Tail>
void nn_block(Index m, const KBlocks& kb, const float* a, Index rows, const Index* row_off,
              Index ras, const float* b, Index ldb, float* c, Index ldc, __m256i tail,
              const Epilogue& e, Index col, bool next) {
  constexpr Index kMr = nn_rows<NV>();
  const Index tiles = (rows + kMr - 1) / kMr;
  const Index base = rows / tiles;
  const Index extra = rows % tiles;
  const Index k = kb.count * kb.len;
  const Index all_tiles = m / rows * tiles;
  const float* panel = b + col + 8 * NV;  // the next block's
  const bool pack = all_tiles > 1 && k > 0;
  const float* bp = b + col;
  Index ldp = ldb;
  if (pack) {
    constexpr Index kWidth = 8 * NV;
    thread_local std::vector<float> buffer;
    if (buffer.size() < static_cast<std::size_t>(k * kWidth)) {
      buffer.resize(static_cast<std::size_t>(k * kWidth));
    }
    float* out = buffer.data();
    const float* in = b + col;
    for (Index q = 0; q < k; ++q, in += ldb, out += kWidth) {
#pragma GCC unroll 3
      for (int v = 0; v < NV; ++v) {
        _mm256_storeu_ps(out + 8 * v, load(in + 8 * v, Tail && v == NV - 1, tail));
      }
    }
    bp = buffer.data();
    ldp = kWidth;
  }
  Index done = 0;
  for (Index r0 = 0; r0 < m; r0 += rows) {
    const float* ar = a + (row_off != nullptr ? row_off[r0 / rows] : r0 * ras);
    Index i = 0;
    for (Index t = 0; t < tiles; ++t, ++done) {
      const Index h = base + (t < extra ? 1 : 0);
      const Index row = r0 + i;
      if (next) {
        for (Index q = done * k / all_tiles; q < (done + 1) * k / all_tiles; ++q) {
          // One 64-byte line holds two vectors.
#pragma GCC unroll 2
          for (int v = 0; v < NV; v += 2) prefetch(panel + q * ldb + 8 * v);
        }
      }
      const Index after = row + h;  // the next tile's first row, if it has base + 1 rows
      if (after + base + 1 <= m) {
        for (Index q = after; q <= after + base; ++q) {
#pragma GCC unroll 2
          for (int v = 0; v < NV; v += 2) {
            prefetch(c + q * ldc + col + 8 * v);
            if (e.gate != nullptr) prefetch(e.gate + q * e.ldg + col + 8 * v);
          }
        }
      }
      const float* gate = e.gate != nullptr ? e.gate + row * e.ldg + col : nullptr;
      if (pack) {
        nn_tile_of<NV, Tail, true>(h, kb, ar + i * ras, ras, bp, ldp, c + row * ldc + col, ldc,
                                   tail, e, gate, col);
      } else {
        nn_tile_of<NV, Tail, false>(h, kb, ar + i * ras, ras, bp, ldp, c + row * ldc + col, ldc,
                                    tail, e, gate, col);
      }
      i += h;
    }
  }
}

// Every column block of C over the row blocks [0, m) in steps of `rows`: blocks of 24
// columns (16 where n is a multiple of 16 but not of 24, e.g. 64), then one partial block.
void nn_columns(Index m, Index n, const KBlocks& kb, const float* a, Index rows,
                const Index* row_off, Index ras, const float* b, Index ldb, float* c, Index ldc,
                const Epilogue& e) {
  const __m256i all = lanes(8);
  Index j = 0;
  if (n % 16 == 0 && n % 24 != 0) {
    for (; j < n; j += 16) {
      nn_block<2, false>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, all, e, j, j + 16 < n);
    }
    return;
  }
  for (; j + 24 <= n; j += 24) {
    nn_block<3, false>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, all, e, j, j + 24 < n);
  }
  const Index rest = n - j;
  if (rest == 16) {
    nn_block<2, false>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, all, e, j, false);
  } else if (rest == 8) {
    nn_block<1, false>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, all, e, j, false);
  } else if (rest > 16) {
    nn_block<3, true>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, lanes(rest - 16), e, j, false);
  } else if (rest > 8) {
    nn_block<2, true>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, lanes(rest - 8), e, j, false);
  } else if (rest > 0) {
    nn_block<1, true>(m, kb, a, rows, row_off, ras, b, ldb, c, ldc, lanes(rest), e, j, false);
  }
}

// ---- C = A B^T: dot products of rows, MR rows of A x NR rows of B ------------------------
// The 16 partial sums of each output (gemm.h) are two vectors, lanes 0-7 and 8-15: per 16
// k, 2 (MR + NR) loads and 2 MR NR FMAs, reduced at the end of each k block.

constexpr int kNtMr = 2;
constexpr int kNtNr = 3;
constexpr Index kNtPanel = 32;

// (t[0] + t[2]) + (t[1] + t[3]) with t[e] = (v[e] + v[8+e]) + (v[4+e] + v[12+e]), the
// order of gemm_avx512.cpp's lane tree, for v = lanes 0-7 in lo and 8-15 in hi.
inline float lane_sum(__m256 lo, __m256 hi) {
  const __m256 u = _mm256_add_ps(lo, hi);  // u[e] = v[e] + v[8+e]
  const __m128 t = _mm_add_ps(_mm256_castps256_ps128(u), _mm256_extractf128_ps(u, 1));
  const __m128 q = _mm_add_ps(t, _mm_movehl_ps(t, t));  // t[0] + t[2], t[1] + t[3]
  return _mm_cvtss_f32(_mm_add_ss(q, _mm_movehdup_ps(q)));
}

template <int MR, int NR>
void nt_tile(Index k, const float* a, Index lda, const float* b, Index ldb, float* c, Index ldc,
             bool first, bool last, const Epilogue& e, Index row, Index col) {
  __m256 lo[MR][NR], hi[MR][NR];
#pragma GCC unroll 2
  for (int i = 0; i < MR; ++i) {
#pragma GCC unroll 3
    for (int j = 0; j < NR; ++j) lo[i][j] = hi[i][j] = _mm256_setzero_ps();
  }
  Index kk = 0;
  for (; kk + 16 <= k; kk += 16) {
    __m256 av[MR];
#pragma GCC unroll 2
    for (int i = 0; i < MR; ++i) {
      av[i] = _mm256_loadu_ps(a + i * lda + kk);
      __asm__("" : "+x"(av[i]));  // loaded once, not folded into NR FMAs
    }
#pragma GCC unroll 3
    for (int j = 0; j < NR; ++j) {
      __m256 bj = _mm256_loadu_ps(b + j * ldb + kk);
      // Keep the row in a register: GCC would otherwise fold the load into each of the MR
      // FMAs, and the loads, not the FMAs, would bound the loop.
      __asm__("" : "+x"(bj));
#pragma GCC unroll 2
      for (int i = 0; i < MR; ++i) lo[i][j] = _mm256_fmadd_ps(av[i], bj, lo[i][j]);
    }
#pragma GCC unroll 2
    for (int i = 0; i < MR; ++i) {
      av[i] = _mm256_loadu_ps(a + i * lda + kk + 8);
      __asm__("" : "+x"(av[i]));
    }
#pragma GCC unroll 3
    for (int j = 0; j < NR; ++j) {
      __m256 bj = _mm256_loadu_ps(b + j * ldb + kk + 8);
      __asm__("" : "+x"(bj));
#pragma GCC unroll 2
      for (int i = 0; i < MR; ++i) hi[i][j] = _mm256_fmadd_ps(av[i], bj, hi[i][j]);
    }
  }
  if (kk < k) {
    // The short last group: every lane takes its FMA, with 0 * 0 past k, as on 16 lanes.
    const __m256i m0 = lanes(k - kk);
    const __m256i m1 = lanes(k - kk - 8);
    __m256 a0[MR], a1[MR];
#pragma GCC unroll 2
    for (int i = 0; i < MR; ++i) {
      a0[i] = _mm256_maskload_ps(a + i * lda + kk, m0);
      a1[i] = _mm256_maskload_ps(a + i * lda + kk + 8, m1);
    }
#pragma GCC unroll 3
    for (int j = 0; j < NR; ++j) {
      const __m256 b0 = _mm256_maskload_ps(b + j * ldb + kk, m0);
      const __m256 b1 = _mm256_maskload_ps(b + j * ldb + kk + 8, m1);
#pragma GCC unroll 2
      for (int i = 0; i < MR; ++i) {
        lo[i][j] = _mm256_fmadd_ps(a0[i], b0, lo[i][j]);
        hi[i][j] = _mm256_fmadd_ps(a1[i], b1, hi[i][j]);
      }
    }
  }
#pragma GCC unroll 2
  for (int i = 0; i < MR; ++i) {
    float* ci = c + i * ldc;
#pragma GCC unroll 3
    for (int j = 0; j < NR; ++j) {
      float r = lane_sum(lo[i][j], hi[i][j]);
      if (!first || e.accumulate) r = ci[j] + r;
      if (last) {
        if (e.bias != nullptr) r = r + e.bias[col + j];
        if (e.relu) r = r > 0.0f ? r : 0.0f;
        if (e.gate != nullptr && !(e.gate[(row + i) * e.ldg + col + j] > 0.0f)) r = 0.0f;
      }
      ci[j] = r;
    }
  }
}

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
  // Per k block and panel of kNtPanel rows of A (128 KB, in L2): each kNtNr rows of B (in
  // L1) against the panel's rows. Every output still meets its k blocks in order.
  const Index block = detail::nt_block(m, k);
  for (Index k0 = 0; k0 < k; k0 += block) {
    const Index kb = std::min(block, k - k0);
    const bool first = k0 == 0;
    const bool last = k0 + kb == k;
    for (Index i0 = 0; i0 < m; i0 += kNtPanel) {
      const Index i1 = std::min(m, i0 + kNtPanel);
      for (Index j = 0; j < n; j += kNtNr) {
        const Index cols = std::min<Index>(kNtNr, n - j);
        const float* bj = b + j * ldb + k0;
        Index i = i0;
        for (; i + kNtMr <= i1; i += kNtMr) {
          nt_edge<kNtMr>(cols, kb, a + i * lda + k0, lda, bj, ldb, c + i * ldc + j, ldc, first,
                         last, e, i, j);
        }
        if (i < i1) {
          nt_edge<1>(cols, kb, a + i * lda + k0, lda, bj, ldb, c + i * ldc + j, ldc, first, last, e,
                     i, j);
        }
      }
    }
  }
}

}  // namespace cosearch::learning::gemm

#endif
