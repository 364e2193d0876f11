// The portable products: Eigen's, for a target with neither AVX-512 nor AVX2 and FMA
// (COSEARCH_NATIVE=OFF, or an old CPU). Each output is then the sum Eigen's own kernels
// choose, so results agree with the native kernels to rounding, not bit for bit
// (docs/RELIABILITY.md, "Across builds").

#include "learning/nn/gemm.h"

#if !defined(__AVX512F__) && !(defined(__AVX2__) && defined(__FMA__))

#include <algorithm>

#include <Eigen/Core>

namespace cosearch::learning::gemm {

const char* kernels() { return "eigen"; }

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

void nn(Index m, Index n, Index k, const float* a, Index ras, Index cas, const float* b, Index ldb,
        float* c, Index ldc, const Epilogue& e) {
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

void nn_gather(Index m, Index n, Index k, const float* a, const Gather& g, const float* b,
               Index ldb, float* c, Index ldc, const Epilogue& e) {
  if (m <= 0 || n <= 0) return;
  using Stride = Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>;
  RowMajor s(g.rows, n);
  for (Index r0 = 0; r0 < m; r0 += g.rows) {
    s.setZero();
    const float* ar = a + g.row_off[r0 / g.rows];
    for (Index q = 0; q * g.len < k; ++q) {
      const Strided am(ar + g.k_off[q], g.rows, g.len, Stride(g.ras, g.cas));
      const Strided bm(b + q * g.len * ldb, g.len, n, Stride(ldb, 1));
      s.noalias() += am * bm;
    }
    Out out(c + r0 * ldc, g.rows, n, Eigen::OuterStride<>(ldc));
    Epilogue er = e;
    if (e.gate != nullptr) er.gate = e.gate + r0 * e.ldg;
    apply(out, s, g.rows, n, er);
  }
}

void nt(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
        Index ldc, const Epilogue& e) {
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

}  // namespace cosearch::learning::gemm

#endif
