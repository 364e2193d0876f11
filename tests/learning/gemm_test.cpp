#include "learning/nn/gemm.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "learning/rng.h"

namespace cosearch::learning::gemm {
namespace {

// Both kernels against a double-precision loop, over random shapes that cover every tile
// size and remainder (rows, columns, a partial last vector, k = 0 and k past one k block),
// strided and transposed operands, each epilogue, and padding that must stay untouched.
TEST(Gemm, MatchesADoubleLoopOnRandomShapesAndEpilogues) {
  Rng rng{42};
  auto draw = [&](std::uint64_t n) { return static_cast<Index>(rng.uniform_int(n)); };
  int checked = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const bool dot = trial % 2 == 1;                   // nt, else nn
    const bool trans = !dot && draw(2) == 1;           // nn with A given transposed
    const Index m = 1 + draw(30);
    const Index n = 1 + draw(140);
    const Index k = trial % 5 == 0 ? draw(4) : 1 + draw(trial % 7 == 0 ? 2100 : 200);
    const Index lda = k + draw(3);
    const Index ldb = (dot ? k : n) + draw(3);
    const Index ldc = n + draw(3);
    const Index ta = m + draw(3);  // row stride of the stored A^T
    std::vector<float> a(static_cast<std::size_t>((trans ? k * ta : m * lda) + 1));
    std::vector<float> b(static_cast<std::size_t>((dot ? n : k) * ldb + 1));
    std::vector<float> c(static_cast<std::size_t>(m * ldc)), bias(static_cast<std::size_t>(n));
    std::vector<float> gate(static_cast<std::size_t>(m * n));
    for (auto* v : {&a, &b, &c, &bias, &gate}) {
      for (float& x : *v) x = static_cast<float>(rng.normal());
    }
    const std::vector<float> before = c;
    const Epilogue e{.accumulate = draw(2) == 1,
                     .bias = draw(2) == 1 ? bias.data() : nullptr,
                     .relu = draw(2) == 1,
                     .gate = draw(2) == 1 ? gate.data() : nullptr,
                     .ldg = n};
    const Index ras = trans ? 1 : lda;
    const Index cas = trans ? ta : 1;
    if (dot) {
      nt(m, n, k, a.data(), lda, b.data(), ldb, c.data(), ldc, e);
    } else {
      nn(m, n, k, a.data(), ras, cas, b.data(), ldb, c.data(), ldc, e);
    }
    for (Index i = 0; i < m; ++i) {
      for (Index j = 0; j < ldc; ++j) {
        const float got = c[static_cast<std::size_t>(i * ldc + j)];
        if (j >= n) {
          ASSERT_EQ(got, before[static_cast<std::size_t>(i * ldc + j)]) << "padding written";
          continue;
        }
        double s = 0, mag = 0;
        for (Index q = 0; q < k; ++q) {
          const double p = static_cast<double>(a[static_cast<std::size_t>(i * ras + q * cas)]) *
                           b[static_cast<std::size_t>(dot ? j * ldb + q : q * ldb + j)];
          s += p;
          mag += std::abs(p);
        }
        if (e.accumulate) s += before[static_cast<std::size_t>(i * ldc + j)];
        if (e.bias != nullptr) s += bias[static_cast<std::size_t>(j)];
        if (e.relu) s = std::max(s, 0.0);
        if (e.gate != nullptr && !(gate[static_cast<std::size_t>(i * n + j)] > 0)) s = 0;
        ASSERT_NEAR(got, s, 1e-5 * (mag + 4)) << "trial " << trial << " (" << i << ", " << j
                                               << ") m " << m << " n " << n << " k " << k;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100000);
}

// nn_gather against a double loop over the same addressing: blocks of rows and of k at
// arbitrary offsets (as a convolution's taps and rows of cells), every tile size of a row
// block, each epilogue.
TEST(Gemm, GatherMatchesADoubleLoop) {
  Rng rng{43};
  auto draw = [&](std::uint64_t n) { return static_cast<Index>(rng.uniform_int(n)); };
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Index rows = 1 + draw(30);
    const Index row_blocks = 1 + draw(3);
    const Index len = 1 + draw(20);
    const Index k_blocks = trial % 9 == 0 ? 0 : 1 + draw(9);
    const Index m = rows * row_blocks, k = len * k_blocks;
    const Index n = 1 + draw(70);
    const Index ras = 1 + draw(20), cas = 1 + draw(20);
    const Index ldb = n + draw(3), ldc = n + draw(3);
    std::vector<Index> row_off(static_cast<std::size_t>(row_blocks));
    std::vector<Index> k_off(static_cast<std::size_t>(std::max<Index>(k_blocks, 1)));
    for (Index& o : row_off) o = draw(500);
    for (Index& o : k_off) o = draw(500);
    const Index a_size = 500 + rows * ras + 500 + len * cas + 1;
    std::vector<float> a(static_cast<std::size_t>(a_size));
    std::vector<float> b(static_cast<std::size_t>(k * ldb + 1));
    std::vector<float> c(static_cast<std::size_t>(m * ldc)), bias(static_cast<std::size_t>(n));
    std::vector<float> gate(static_cast<std::size_t>(m * n));
    for (auto* v : {&a, &b, &c, &bias, &gate}) {
      for (float& x : *v) x = static_cast<float>(rng.normal());
    }
    const std::vector<float> before = c;
    const Epilogue e{.accumulate = draw(2) == 1,
                     .bias = draw(2) == 1 ? bias.data() : nullptr,
                     .relu = draw(2) == 1,
                     .gate = draw(2) == 1 ? gate.data() : nullptr,
                     .ldg = n};
    const Gather g{.rows = rows,
                   .row_off = row_off.data(),
                   .len = len,
                   .k_off = k_off.data(),
                   .ras = ras,
                   .cas = cas};
    nn_gather(m, n, k, a.data(), g, b.data(), ldb, c.data(), ldc, e);
    for (Index i = 0; i < m; ++i) {
      for (Index j = 0; j < ldc; ++j) {
        const auto at = static_cast<std::size_t>(i * ldc + j);
        if (j >= n) {
          ASSERT_EQ(c[at], before[at]) << "padding written";
          continue;
        }
        double s = 0, mag = 0;
        for (Index q = 0; q < k; ++q) {
          const Index ai = row_off[static_cast<std::size_t>(i / rows)] + (i % rows) * ras +
                           k_off[static_cast<std::size_t>(q / len)] + (q % len) * cas;
          const double p = static_cast<double>(a[static_cast<std::size_t>(ai)]) *
                           b[static_cast<std::size_t>(q * ldb + j)];
          s += p;
          mag += std::abs(p);
        }
        if (e.accumulate) s += before[at];
        if (e.bias != nullptr) s += bias[static_cast<std::size_t>(j)];
        if (e.relu) s = std::max(s, 0.0);
        if (e.gate != nullptr && !(gate[static_cast<std::size_t>(i * n + j)] > 0)) s = 0;
        ASSERT_NEAR(c[at], s, 1e-5 * (mag + 4))
            << "trial " << trial << " (" << i << ", " << j << ") rows " << rows << " n " << n;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50000);
}

// ---- The summation order (gemm.h) -------------------------------------------------------
// A scalar loop of the documented order, one output at a time, in float with std::fma. The
// native kernels (AVX-512 or AVX2) must equal it bit for bit, so that two machines with
// different vector widths compute the same bits; Eigen's products (the portable build) need
// only agree to rounding and are checked by the tests above.

float epilogue(float s, const Epilogue& e, float c, Index j, Index gate_at) {
  if (e.accumulate) s = c + s;
  if (e.bias != nullptr) s = s + e.bias[j];
  if (e.relu) s = s > 0.0f ? s : 0.0f;
  if (e.gate != nullptr && !(e.gate[gate_at] > 0.0f)) s = 0.0f;
  return s;
}

// nt's order for one output: blocks of 1024 k (all of k when m <= 4), 16 lane chains in a
// block, the lane tree, then the blocks added to C in order.
float ordered_dot(Index m, Index k, const float* a, const float* b, float c, const Epilogue& e,
                  Index j, Index gate_at) {
  if (k == 0) return epilogue(0.0f, e, c, j, gate_at);
  const Index block = m <= 4 ? k : 1024;
  float out = c;
  for (Index k0 = 0; k0 < k; k0 += block) {
    const Index len = std::min(block, k - k0);
    float v[16] = {};
    const Index padded = (len + 15) / 16 * 16;
    for (Index q = 0; q < padded; ++q) {
      const bool in = q < len;
      v[q % 16] = std::fma(in ? a[k0 + q] : 0.0f, in ? b[k0 + q] : 0.0f, v[q % 16]);
    }
    float t[4];
    for (int l = 0; l < 4; ++l) t[l] = (v[l] + v[8 + l]) + (v[4 + l] + v[12 + l]);
    const float s = (t[0] + t[2]) + (t[1] + t[3]);
    out = (k0 == 0 && !e.accumulate) ? s : out + s;
  }
  Epilogue tail = e;
  tail.accumulate = false;  // C was added block by block above
  return epilogue(out, tail, 0.0f, j, gate_at);
}

bool same_bits(float x, float y) {
  return std::bit_cast<std::uint32_t>(x) == std::bit_cast<std::uint32_t>(y);
}

TEST(Gemm, NativeKernelsSumInTheDocumentedOrder) {
  if (std::string(kernels()) == "eigen") GTEST_SKIP() << "portable build: Eigen's products";
  Rng rng{44};
  auto draw = [&](std::uint64_t n) { return static_cast<Index>(rng.uniform_int(n)); };
  int checked = 0;
  for (int trial = 0; trial < 900; ++trial) {
    const int kind = trial % 3;  // 0 nn, 1 nt, 2 nn_gather
    const Index m = 1 + draw(kind == 2 ? 8 : 30);
    const Index n = 1 + draw(100);
    const Index k = trial % 11 == 0 ? draw(3) : 1 + draw(trial % 7 == 0 ? 2600 : 150);
    const Index lda = k + draw(3), ldb = (kind == 1 ? k : n) + draw(3), ldc = n + draw(3);
    const Index row_blocks = kind == 2 ? 1 + draw(3) : 1;
    const Index rows = m, mm = m * row_blocks;
    std::vector<float> a(static_cast<std::size_t>(mm * lda + 1));
    std::vector<float> b(static_cast<std::size_t>((kind == 1 ? n : k) * ldb + 1));
    std::vector<float> c(static_cast<std::size_t>(mm * ldc)), bias(static_cast<std::size_t>(n));
    std::vector<float> gate(static_cast<std::size_t>(mm * n));
    for (auto* v : {&a, &b, &c, &bias, &gate}) {
      for (float& x : *v) x = static_cast<float>(rng.normal());
    }
    const std::vector<float> before = c;
    const Epilogue e{.accumulate = draw(2) == 1,
                     .bias = draw(2) == 1 ? bias.data() : nullptr,
                     .relu = draw(2) == 1,
                     .gate = draw(2) == 1 ? gate.data() : nullptr,
                     .ldg = n};
    // The gathered A: row block r is rows [r*rows, (r+1)*rows) of the plain A; k in blocks
    // of one column each (the finest split), at their plain offsets.
    std::vector<Index> row_off, k_off;
    for (Index r = 0; r < row_blocks; ++r) row_off.push_back(r * rows * lda);
    for (Index q = 0; q < std::max<Index>(k, 1); ++q) k_off.push_back(q);
    if (kind == 0) {
      nn(mm, n, k, a.data(), lda, 1, b.data(), ldb, c.data(), ldc, e);
    } else if (kind == 1) {
      nt(mm, n, k, a.data(), lda, b.data(), ldb, c.data(), ldc, e);
    } else {
      const Gather g{.rows = rows,
                     .row_off = row_off.data(),
                     .len = 1,
                     .k_off = k_off.data(),
                     .ras = lda,
                     .cas = 1};
      nn_gather(mm, n, k, a.data(), g, b.data(), ldb, c.data(), ldc, e);
    }
    for (Index i = 0; i < mm; ++i) {
      for (Index j = 0; j < n; ++j) {
        const auto at = static_cast<std::size_t>(i * ldc + j);
        const float* ai = a.data() + i * lda;
        float want;
        if (kind == 1) {
          want = ordered_dot(mm, k, ai, b.data() + j * ldb, before[at], e, j, i * n + j);
        } else {
          float s = 0.0f;
          for (Index q = 0; q < k; ++q)
            s = std::fma(ai[q], b[static_cast<std::size_t>(q * ldb + j)], s);
          want = epilogue(s, e, before[at], j, i * n + j);
        }
        ASSERT_TRUE(same_bits(c[at], want))
            << kernels() << " kind " << kind << " trial " << trial << " (" << i << ", " << j
            << ") m " << mm << " n " << n << " k " << k << ": " << c[at] << " vs " << want;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100000);
}

TEST(Gemm, IsBitForBitRepeatable) {
  Rng rng{5};
  std::vector<float> a(64 * 300), b(300 * 70), c1(64 * 70), c2(64 * 70);
  for (float& x : a) x = static_cast<float>(rng.normal());
  for (float& x : b) x = static_cast<float>(rng.normal());
  nn(64, 70, 300, a.data(), 300, 1, b.data(), 70, c1.data(), 70);
  nn(64, 70, 300, a.data(), 300, 1, b.data(), 70, c2.data(), 70);
  EXPECT_EQ(c1, c2);
  nt(64, 1, 300, a.data(), 300, b.data(), 300, c1.data(), 1);
  nt(64, 1, 300, a.data(), 300, b.data(), 300, c2.data(), 1);
  EXPECT_EQ(c1, c2);
}

}  // namespace
}  // namespace cosearch::learning::gemm
